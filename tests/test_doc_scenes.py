"""Every scene the documentation shows validates as it stands (a scene: a YAML block with a
model, or with hopper and bulk); the README's commands are run by tests/test_workflow.py."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

from pipeline.hopperdesign.scene import is_hopper_scene, validate_hopper
from pipeline.scene import validate
from pipeline.silo import is_loads_scene, validate_loads

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]


def scenes():
    for doc in DOCS:
        blocks = re.findall(r"^```yaml\n(.*?)^```", doc.read_text(), flags=re.M | re.S)
        for i, block in enumerate(blocks):
            raw = yaml.safe_load(block)
            if isinstance(raw, dict) and ("model" in raw or is_hopper_scene(raw)):
                yield pytest.param(raw, id=f"{doc.name}-{i}")


@pytest.mark.parametrize("raw", list(scenes()))
def test_every_scene_in_the_docs_validates(raw):
    raw = {"name": "doc", **raw}
    if is_hopper_scene(raw):
        validate_hopper(raw)
    elif is_loads_scene(raw):
        validate_loads(raw)
    else:
        validate(raw)


def test_the_docs_show_scenes_at_all():
    assert len(list(scenes())) >= 5
