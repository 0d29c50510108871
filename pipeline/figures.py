"""Figures: one function per figure, each reading products only and writing PNG and PDF."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import xarray as xr


def _save(fig, out: str | Path) -> list[Path]:
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for suffix in (".png", ".pdf"):
        p = out.with_suffix(suffix)
        tmp = p.with_name(f".{p.name}.tmp{suffix}")
        fig.savefig(tmp, dpi=150, bbox_inches="tight")
        tmp.replace(p)
        paths.append(p)
    plt.close(fig)
    return paths


def janssen_moments(friction: xr.Dataset, density: xr.Dataset, out: str | Path) -> list[Path]:
    """Stochastic Janssen: exact mean +- std, the paper's approximation, Monte Carlo bands.

    Parameters
    ----------
    friction, density : xarray.Dataset
        :func:`pipeline.products.ensemble_moments` of a friction-noise and a density-noise
        ensemble.
    out : path
        Figure path; ``.png`` and ``.pdf`` are written.
    """
    fig, axes = plt.subplots(2, 2, figsize=(11, 8))
    for col, (p, label) in enumerate(
        [
            (friction, "friction noise, eq. (randomjansen)"),
            (density, "density noise, eq. (randomdensity)"),
        ]
    ):
        y = p.y.values
        eps = float(p.eps_friction if col == 0 else p.eps_density)
        n = int(p.attrs["realizations"])
        top, bot = axes[0, col], axes[1, col]
        top.fill_between(
            y,
            p["mean"] - p["std"],
            p["mean"] + p["std"],
            color="tab:blue",
            alpha=0.25,
            lw=0,
            label=f"Monte Carlo mean ± std (N = {n})",
        )
        top.plot(y, p["mean"], color="tab:blue", lw=1)
        top.plot(y, p.exact_mean, "k", lw=1.5, label="exact mean (Janssen)")
        top.plot(y, p.exact_mean + p.exact_std, "k", lw=0.8)
        top.plot(y, p.exact_mean - p.exact_std, "k", lw=0.8, label="exact mean ± std")
        if "saturation_std" in p:
            top.plot(y, p.exact_mean + p.saturation_std, "r--", lw=0.9)
            top.plot(
                y,
                p.exact_mean - p.saturation_std,
                "r--",
                lw=0.9,
                label="paper's form (saturation approx.)",
            )
        top.set_title(
            f"{label}\nε = {eps:g}, φ = {float(p.phi):g}°, δ = {float(p.delta):g}°", fontsize=10
        )
        top.set_ylabel(r"$\bar\sigma$  [$\rho g D$]")
        top.legend(fontsize=8, loc="lower right")

        bot.fill_between(
            y,
            p["std"] - 2 * p.std_se,
            p["std"] + 2 * p.std_se,
            color="tab:blue",
            alpha=0.3,
            lw=0,
            label="Monte Carlo std ± 2 SE",
        )
        bot.plot(y, p.exact_std, "k", lw=1.5, label="exact std")
        if "saturation_std" in p:
            bot.plot(y, p.saturation_std, "r--", lw=1, label="paper's form")
        # log axes show the top of the bin, where the paper's form fails (std ~ y, not y^1.5)
        bot.set_xscale("log")
        bot.set_yscale("log")
        bot.set_xlim(y[1], y[-1])
        bot.set_xlabel(r"depth $y$  [$D$]")
        bot.set_ylabel(r"std of $\bar\sigma$  [$\rho g D$]")
        bot.legend(fontsize=8, loc="lower right")
        top.set_xlabel(r"depth $y$  [$D$]")
    fig.suptitle("Stochastic Janssen equation (Itô): exact moments against Monte Carlo")
    return _save(fig, out)
