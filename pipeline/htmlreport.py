"""What binstress's HTML reports share: the style, a table, a figure as a base64 PNG, and a
file written whole (temporary file, then rename) after a check of the free space."""

from __future__ import annotations

import base64
import html
import io
import os
from pathlib import Path

from .store import check_space, temporary_path

STYLE = """
body { font-family: sans-serif; max-width: 72em; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1.5em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
pre { background: #f6f6f6; padding: 0.8em; overflow-x: auto; }
img { max-width: 100%; border: 1px solid #ddd; margin: 0.5em 0; }
.warn { color: #a33; }
"""


def write_bytes_atomic(path: Path, data: bytes) -> None:
    """``data`` into ``path`` whole, or not at all."""
    check_space(path, len(data))
    tmp = temporary_path(path)
    try:
        tmp.write_bytes(data)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()


def png_base64(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=110, bbox_inches="tight")
    return base64.b64encode(buf.getvalue()).decode("ascii")


def table(rows: list[list], head: list[str], left: int = 0) -> str:
    """An HTML table; the first ``left`` columns left-aligned, floats to 4 digits."""

    def cell(v, i, tag):
        cls = ' class="l"' if i < left else ""
        if isinstance(v, float):
            v = f"{v:.4g}"
        return f"<{tag}{cls}>{html.escape(str(v))}</{tag}>"

    h = "".join(cell(v, i, "th") for i, v in enumerate(head))
    body = "".join(
        "<tr>" + "".join(cell(v, i, "td") for i, v in enumerate(r)) + "</tr>" for r in rows
    )
    return f"<table><thead><tr>{h}</tr></thead><tbody>{body}</tbody></table>"


def figure(caption: str, png: str) -> str:
    e = html.escape
    return (
        f"<figure><img alt='{e(caption)}' src='data:image/png;base64,{png}'>"
        f"<figcaption>{e(caption)}</figcaption></figure>"
    )
