"""Figures: one function per figure, each reading products only and writing PNG and PDF."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import xarray as xr

from .errors import ResultFileError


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


def _panels(datasets, labels):
    """One panel per label group ('group: curve'); returns the figure and
    [(axes, group, [(dataset, curve label), ...]), ...] in the labels' order."""
    groups: dict[str, list] = {}
    for ds, lab in zip(datasets, labels, strict=True):
        g, _, c = lab.partition(": ")
        groups.setdefault(g if c else "", []).append((ds, c or g))
    fig, axes = plt.subplots(1, len(groups), figsize=(6 * len(groups), 4.5), squeeze=False)
    return fig, [(ax, g, items) for ax, (g, items) in zip(axes[0], groups.items(), strict=True)]


def depth_profiles(datasets, labels, title, out, wall: bool = True) -> list[Path]:
    """sigma_yy against depth at the centerline (and the wall), with the Janssen curve.

    ``datasets`` are :func:`pipeline.products.profiles` products; labels 'panel: curve'.
    """
    fig, panels = _panels(datasets, labels)
    for ax, g, items in panels:
        for i, (p, lab) in enumerate(items):
            color = f"C{i}"
            ax.plot(p.y, p.center.squeeze(), color=color, lw=1.2, label=f"{lab} centerline")
            if wall:
                ax.plot(p.y, p.wall.squeeze(), color=color, lw=1.0, ls="--", label=f"{lab} wall")
            ax.plot(p.y, p.janssen, color=color, lw=0.8, ls=":", label=f"{lab} Janssen")
        ax.set_title(g)
        ax.set_xlabel(r"depth $y$  [$D$]")
        ax.set_ylabel(r"$\sigma_{yy}$  [$\rho g D$]")
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, out)


def cross_sections(datasets, labels, title, out) -> list[Path]:
    """sigma_yy across the bin at one depth (:func:`pipeline.products.cross_section`)."""
    fig, panels = _panels(datasets, labels)
    for ax, g, items in panels:
        for p, lab in items:
            ax.plot(p.x, p.sigma_yy.squeeze(), marker=".", ms=3, label=lab)
        ax.set_title(f"{g}, y = {items[0][0].attrs['depth']:.3g}")
        ax.set_xlabel(r"position across the bin $x$  [$D$]")
        ax.set_ylabel(r"$\sigma_{yy}$  [$\rho g D$]")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, out)


def fluctuations(datasets, labels, title, out, offset: float = 0.05) -> list[Path]:
    """Normalized centerline deviation over the window (first realization), offset by 0.05
    per curve as in the paper's Fig. 5 (:func:`pipeline.products.saturation_stats`)."""
    fig, panels = _panels(datasets, labels)
    for ax, g, items in panels:
        for i, (p, lab) in enumerate(items):
            d = p.deviation.isel(realization=0)
            ax.plot(
                d.y,
                d + i * offset,
                lw=0.7,
                label=f"{lab}: half range {float(p.half_range.mean()):.3f}, "
                f"std {float(p['std'].mean()):.4f}",
            )
        ax.set_title(g)
        ax.set_xlabel(r"depth $y$  [$D$]")
        ax.set_ylabel(r"$(\sigma_{yy} - \mathrm{mean})/\mathrm{mean}$ (offset)")
        ax.legend(fontsize=7)
    fig.suptitle(title)
    return _save(fig, out)


def spectra(datasets, labels, title, out) -> list[Path]:
    """log10 Welch power against wavenumber, mean over realizations with a 2-SE band."""
    import numpy as np

    fig, panels = _panels(datasets, labels)
    for ax, g, items in panels:
        for p, lab in items:
            k = p.wavenumber.values[1:]
            pw, se = p.power.values[1:], p.power_se.values[1:]
            line = ax.plot(k, np.log10(pw), lw=1, label=lab)[0]
            lo = np.log10(np.maximum(pw - 2 * se, pw * 1e-3))
            ax.fill_between(k, lo, np.log10(pw + 2 * se), color=line.get_color(), alpha=0.2, lw=0)
        ax.set_title(g)
        # the decades above ~20 cycles per D are the scheme's dissipation range
        ax.set_xscale("log")
        ax.set_xlabel(r"wavenumber  [cycles per $D$]")
        ax.set_ylabel(r"$\log_{10}$ power  [$D$]")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, out)


def histogram(datasets, labels, title, out) -> list[Path]:
    """Histogram of the normalized deviation with the best-fit Gaussian and exponential."""
    fig, axes = plt.subplots(1, len(datasets), figsize=(6 * len(datasets), 4.5), squeeze=False)
    for ax, p, lab in zip(axes[0], datasets, labels, strict=True):
        w = float(p.deviation[1] - p.deviation[0])
        ax.bar(
            p.deviation,
            p.density,
            width=w,
            color="0.75",
            label=f"{lab} (N = {p.attrs['realizations']})",
        )
        ax.plot(p.deviation, p.gaussian, "C0", label="best-fit Gaussian")
        ax.plot(p.deviation, p.exponential, "C3--", label="best-fit exponential (Laplace)")
        a = p.attrs
        ax.set_title(
            f"y = {a['depth']:g}: skew {a['skewness']:.3f}, excess kurtosis "
            f"{a['excess_kurtosis']:.3f}, "
            + (
                f"normality p = {a['normaltest_pvalue']:.2g}"
                if "normaltest_pvalue" in a
                else "normality test not run (too few)"
            ),
            fontsize=9,
        )
        ax.set_xlabel(r"$(\sigma_{yy} - \mathrm{mean})/\mathrm{mean}$")
        ax.set_ylabel("probability density")
        ax.legend(fontsize=8)
    fig.suptitle(title)
    return _save(fig, out)


def work_precision(ds: xr.Dataset, out) -> list[Path]:
    """Error at y = 10 against wall-clock seconds (benchmarks/work_precision.py): a row per
    case, a column per norm, a line per scheme with its fitted order in dx (dashed: the
    same runs in float32, where the study has them); the reference's own (Richardson)
    error as a dotted line."""
    norms = {"center": "centerline", "wall": "wall", "l1": "L1 of the profile"}
    cases = list(ds.case.values)
    fig, axes = plt.subplots(
        len(cases), len(norms), figsize=(5 * len(norms), 4 * len(cases)), squeeze=False
    )
    for row, case in zip(axes, cases, strict=True):
        for ax, (k, name) in zip(row, norms.items(), strict=True):
            for i, scheme in enumerate(ds.scheme.values):
                d = ds.sel(case=case, scheme=scheme)
                order = float(d[f"order_dx_{k}"])
                ax.loglog(
                    d.seconds,
                    d[f"error_{k}"],
                    "o-",
                    color=f"C{i}",
                    ms=4,
                    label=f"{scheme} (order {order:.2f} in dx)",
                )
                if f"error_{k}_float32" in d:
                    ax.loglog(
                        d.seconds_float32,
                        d[f"error_{k}_float32"],
                        "x--",
                        color=f"C{i}",
                        ms=4,
                        lw=0.8,
                        label=f"{scheme}, float32" if k == "center" else None,
                    )
            ax.axhline(
                float(ds[f"reference_error_{k}"].sel(case=case)),
                color="k",
                ls=":",
                label="reference error (Richardson)",
            )
            ax.set_title(f"{str(case).replace('_', ', ')}: {name}", fontsize=10)
            ax.set_xlabel("wall-clock seconds (1 realization, 1 core)")
            ax.set_ylabel(r"|error| of $\sigma_{yy}$ at $y = 10$  [$\rho g D$]")
            ax.legend(fontsize=7)
    fig.suptitle(
        "What accuracy costs: equilibrium solver, Coulomb wall, deterministic, "
        f"dx = 1/{int(ds.nx[0])} ... 1/{int(ds.nx[-1])} (halving)"
    )
    fig.tight_layout()
    return _save(fig, out)


def noise_grid(ds: xr.Dataset, out) -> list[Path]:
    """Fluctuation amplitude against dx with its Monte Carlo error bar
    (benchmarks/noise_grid.py): one panel per wall reading, one line per sweep."""
    walls = list(ds.wall.values)
    fig, axes = plt.subplots(1, len(walls), figsize=(6 * len(walls), 4.5), squeeze=False)
    for ax, wall in zip(axes[0], walls, strict=True):
        for i, sweep in enumerate(ds.sweep.values):
            d = ds.sel(wall=wall, sweep=sweep)
            ax.errorbar(
                d.dx,
                d.fluctuation_std,
                yerr=2 * d.fluctuation_se,
                fmt="o-",
                color=f"C{i}",
                capsize=3,
                label=str(sweep).replace("_", " ") + " (bars: 2 SE)",
            )
        ax.set_xscale("log")
        ax.set_xticks(ds.dx.values, [f"1/{int(n)}" for n in ds.nx.values])
        ax.minorticks_off()
        ax.invert_xaxis()
        ax.set_xlabel("dx  [D]")
        ax.set_ylabel("std of normalized centerline $\\sigma_{yy}$, 20 < y < 50")
        ax.set_title(f"wall: {wall}")
        ax.legend(fontsize=8)
    fig.suptitle(
        f"The noise model depends on the grid: zeta 0.1, {int(ds.attrs['realizations'])} "
        "realizations per point"
    )
    return _save(fig, out)


def merge_grid_studies(parts: list[xr.Dataset]) -> xr.Dataset:
    """One grid study from several of its result files (a study extended to finer grids
    or more walls in later runs): the union of their points.

    The runs share the seed, so where two files hold the same point they must agree; they
    do to rounding (the fine runs repeat the coarse grids), and anything more is refused
    rather than one of them silently kept. Timings (``seconds``) differ by nature and are
    dropped.
    """
    import numpy as np

    merged = parts[0].drop_vars("seconds", errors="ignore")
    for part in parts[1:]:
        part = part.drop_vars("seconds", errors="ignore")
        a, b = xr.align(merged.fluctuation_std, part.fluctuation_std, join="inner")
        both = np.isfinite(a.values) & np.isfinite(b.values)
        if not np.allclose(a.values[both], b.values[both], rtol=1e-9, atol=0):
            raise ResultFileError(
                "grid studies disagree where they overlap (by "
                f"{float(abs(a - b).max()):.3g}): not runs of one study"
            )
        merged = merged.combine_first(part)
    # combine_first sorts the labels; keep them in the order the files give them
    for dim in merged.dims:
        if merged[dim].dtype.kind in "OUS":
            order = list(dict.fromkeys(v for d in parts for v in d[dim].values.tolist()))
            merged = merged.reindex({dim: order})
    return merged


def field_grid_studies(parts: list[xr.Dataset], out) -> list[Path]:
    """:func:`field_grid` from any number of study files: the field-grid results (with an
    ``ell`` axis) merged into one, and the noise-grid results (with a ``sweep`` axis) into
    the other."""
    fields = [d for d in parts if "ell" in d.dims]
    nodewise = [d for d in parts if "sweep" in d.dims]
    if not fields or not nodewise or len(fields) + len(nodewise) != len(parts):
        raise ResultFileError(
            "plot field-grid: give field-grid study results (an ell axis) and noise-grid "
            "study results (a sweep axis)"
        )
    return field_grid(merge_grid_studies(fields), merge_grid_studies(nodewise), out)


def field_grid(fields: xr.Dataset, nodewise: xr.Dataset, out) -> list[Path]:
    """Fluctuation amplitude against dx with correlated friction (one line per ell, study
    field-grid) beside the paper's node-wise noise at the same cfl (study noise-grid): one
    panel per wall reading, bars 2 SE. A line stops where its study did (the finest grids
    were run for some walls and ells only)."""
    walls = [w for w in fields.wall.values if w in nodewise.wall.values]
    fig, axes = plt.subplots(1, len(walls), figsize=(6 * len(walls), 4.5), squeeze=False)
    for ax, wall in zip(axes[0], walls, strict=True):
        d = nodewise.sel(wall=wall, sweep="fixed_cfl")
        d = d.where(d.fluctuation_std.notnull(), drop=True)
        ax.errorbar(
            d.dx, d.fluctuation_std, yerr=2 * d.fluctuation_se, fmt="x--", color="0.4",
            capsize=3, label="node-wise (the paper's noise)",
        )  # fmt: skip
        for i, ell in enumerate(fields.ell.values):
            f = fields.sel(wall=wall, ell=ell)
            f = f.where(f.fluctuation_std.notnull(), drop=True)
            if f.dx.size == 0:
                continue
            ax.errorbar(
                f.dx, f.fluctuation_std, yerr=2 * f.fluctuation_se, fmt="o-", color=f"C{i}",
                capsize=3, label=f"field, ell = {ell:g} D",
            )  # fmt: skip
        ax.set_xscale("log")
        drawn = fields.sel(wall=wall).fluctuation_std.notnull().any("ell")
        dxs = (*fields.dx.values[drawn.values], *d.dx.values)
        nx = sorted({round(1 / v) for v in dxs})
        ax.set_xticks([1 / n for n in nx], [f"1/{int(n)}" for n in nx])
        ax.minorticks_off()
        ax.invert_xaxis()
        ax.set_xlabel("dx  [D]")
        ax.set_ylabel("std of normalized centerline $\\sigma_{yy}$, 20 < y < 50")
        ax.set_title(f"wall: {wall}, cfl {fields.attrs.get('cfl', '')}")
        ax.legend(fontsize=8)
    fig.suptitle(
        "Correlated friction: the amplitude rises towards a limit as dx -> 0 (slowly); "
        "node-wise noise shows none "
        f"(zeta 0.1 on both frictions, {int(fields.attrs['realizations'])} realizations)"
    )
    fig.tight_layout()
    return _save(fig, out)


def field_beyond(ds: xr.Dataset, out) -> list[Path]:
    """The correlated-friction model beyond the paper (study field-beyond): amplitude against
    ell and against zeta, the spectra of Figure 6 at ell 0.1, the histogram of Figure 7 at
    ell 0.1, and the (zeta, ell) contour of the fluctuations the paper quotes."""
    import numpy as np

    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5))
    ax = axes[0, 0]
    finite = ds.ell.values < 100
    for i, wall in enumerate(ds.wall.values):
        d = ds.sel(wall=wall)
        ax.errorbar(
            d.ell[finite], d.amp_ell[finite], yerr=2 * d.amp_ell_se[finite], fmt="o-",
            color=f"C{i}", capsize=3, label=f"{wall} wall",
        )  # fmt: skip
        inf = d.amp_ell[~finite]
        if inf.size:
            ax.axhline(float(inf[0]), color=f"C{i}", ls=":", lw=1)
    ax.set_xscale("log")
    ax.set_xlabel("correlation length ell  [D]")
    ax.set_ylabel("fluctuation amplitude (std)")
    ax.set_title("zeta 0.1 on both frictions (dotted: ell = 1e6)")
    ax.legend(fontsize=8)

    ax = axes[0, 1]
    for i, wall in enumerate(ds.wall.values):
        d = ds.sel(wall=wall)
        ax.errorbar(
            d.zeta, d.amp_zeta, yerr=2 * d.amp_zeta_se, fmt="o", color=f"C{i}", capsize=3,
            label=f"{wall} wall",
        )  # fmt: skip
        # the linear response through the smallest spread
        z0 = float(d.zeta[0])
        slope = float(d.amp_zeta[0]) / z0
        zz = np.linspace(0, float(d.zeta.max()), 20)
        ax.plot(zz, slope * zz, color=f"C{i}", ls="--", lw=1)
    ax.set_xlabel("zeta")
    ax.set_ylabel("fluctuation amplitude (std)")
    ax.set_title("ell 0.1; dashed: linear from the smallest zeta")
    ax.legend(fontsize=8)

    ax = axes[0, 2]
    for i, case in enumerate(ds.case.values):
        d = ds.sel(case=case, wall="paper")
        k = d.wavenumber.values[1:]
        m, se = d.spectrum.values[1:], d.spectrum_se.values[1:]
        ax.plot(k, m, color=f"C{i}", label=f"{case}: amplitude {float(d.amp_case):.4f}")
        ax.fill_between(k, np.maximum(m - 2 * se, 1e-30), m + 2 * se, color=f"C{i}", alpha=0.25)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("wavenumber  [cycles / D]")
    ax.set_ylabel("Welch power of the normalized deviation")
    ax.set_title("Fig. 6 again, ell 0.1, paper wall (bands 2 SE)")
    ax.legend(fontsize=8)

    ax = axes[1, 0]
    d = ds.deviation.values
    ax.hist(d, bins=50, density=True, color="C0", alpha=0.6)
    xs = np.linspace(d.min(), d.max(), 200)
    sd = d.std()
    ax.plot(xs, np.exp(-0.5 * (xs / sd) ** 2) / (sd * np.sqrt(2 * np.pi)), "k--")
    ax.set_xlabel(f"normalized deviation of centerline sigma_yy at y = {ds.deviation_depth:g}")
    ax.set_title(
        f"Fig. 7 again, ell 0.1: {d.size} realizations, skew {ds.deviation_skewness:.2f}, "
        f"kurt {ds.deviation_excess_kurtosis:.2f}, p = {ds.normaltest_pvalue:.2g}",
        fontsize=9,
    )

    ax = axes[1, 1]
    z, e = ds.cal_zeta.values, ds.cal_ell.values
    cs = ax.contourf(e, z, ds.calibration.values, levels=12, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="amplitude (std)")
    for lev, st, lab in (
        ((0.15, 0.20), "-", "std 15-20%"),
        ((0.075, 0.10), "--", "+-2 std = 15-20%"),
    ):
        c = ax.contour(e, z, ds.calibration.values, levels=list(lev), colors="w", linestyles=st)
        ax.clabel(c, fmt=lambda v, lab=lab: f"{v:.3g}", fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("ell  [D]")
    ax.set_ylabel("zeta")
    ax.set_title("paper wall: solid std 0.15/0.20, dashed std 0.075/0.10", fontsize=9)
    axes[1, 2].axis("off")
    axes[1, 2].text(
        0.0, 0.9,
        "zeta = 0.1 is the paper's phi +- 1.5 deg, delta +- 0.75 deg\n"
        "(tan phi +- 6%, its '5% variation in the friction coefficient');\n"
        "its '15-20% variation' is zeta 0.25-0.33.\n"
        "Paper: experiments show fluctuations 'up to about 20%'.",
        fontsize=9, va="top",
    )  # fmt: skip
    fig.suptitle(
        f"Beyond the paper: correlated friction ({ds.attrs['scene']}, "
        f"{int(ds.attrs['realizations'])} realizations per point)",
        fontsize=10,
    )
    fig.tight_layout()
    return _save(fig, out)


def hopper_charts(ds: xr.Dataset, out) -> list[Path]:
    """Jenike's mass-flow chart of the cone (theta_c against phi_w for several delta, the
    closed form dashed) and P(funnel flow) against the design margin for three spreads of
    the wall friction (binstress study hopper-charts)."""
    fig, (a, b) = plt.subplots(1, 2, figsize=(12, 5))
    for i, d in enumerate((30, 40, 50, 60, 70)):
        sel = ds.sel(delta=d)
        a.plot(ds.phi_w, sel.theta_c, f"C{i}", lw=1.4, label=f"delta {d}")
        cf = sel.theta_c_closed_form
        a.plot(ds.phi_w, cf.where(cf > 0), f"C{i}", ls="--", lw=0.8)
    a.set_xlabel("wall friction angle phi_w [deg]")
    a.set_ylabel("theta_c [deg] (cone; dashed: closed form)")
    a.set_title("mass flow below the curve, funnel flow above")
    a.grid(alpha=0.3)
    a.legend(fontsize=8)
    styles = ("-", "--")
    for i, d in enumerate(ds.delta_odds.values):
        for j, s in enumerate(ds.spread.values):
            p = ds.p_funnel.sel(delta_odds=d, spread=s)
            b.semilogy(ds.margin, p.where(p > 0), f"C{j}", ls=styles[i % 2],
                       label=f"delta {d:g}, std {s:g} deg")  # fmt: skip
    b.axvline(3.0, color="k", lw=0.8, ls=":", label="the customary 3 deg")
    b.axhline(1e-3, color="0.5", lw=0.8)
    b.set_ylim(1e-6, 1)
    b.set_xlabel("margin below theta_c(mean phi_w) [deg]")
    b.set_ylabel("P(funnel flow)")
    b.set_title(f"random wall friction, mean {ds.attrs['mean_wall_friction_deg']:g} deg")
    b.grid(alpha=0.3)
    b.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out)


def loads(ds: xr.Dataset, out) -> list[Path]:
    """Silo wall pressures in kPa against depth (binstress loads): the code's three load
    cases, the patch-inclusive design pressure, the stochastic ensemble's mean with its
    5-95% band, and on a second axis the probability of exceeding the design pressures."""
    fig, ax = plt.subplots(figsize=(7.5, 6))
    z = ds.z.values
    styles = {"max_normal_pressure": "-", "max_wall_friction": "--", "max_vertical_load": ":"}
    for case, st in styles.items():
        ax.plot(ds.p_hf.sel(load_case=case), z, "k" + st, lw=1.2, label=f"p_hf, {case}")
    design = ds.p_hf.sel(load_case="max_normal_pressure")
    c_pf = float(ds.attrs["C_pf"])
    ax.plot((1 + c_pf) * design, z, color="C3", lw=1.5, label=f"(1 + C_pf) p_hf, C_pf = {c_pf:.3f}")
    if "p_h_mean" in ds:
        ax.fill_betweenx(z, ds.p_h_q05, ds.p_h_q95, color="C0", alpha=0.3, label="ensemble 5-95%")
        ax.plot(ds.p_h_mean, z, color="C0", lw=1.5, label="ensemble mean p_h")
        ax2 = ax.twiny()
        ax2.plot(ds.exceed_filling, z, color="C1", lw=1, label="P(p_h > p_hf)")
        ax2.plot(ds.exceed_patch, z, color="C2", lw=1, label="P(p_h > (1 + C_pf) p_hf)")
        ax2.set_xlabel("exceedance probability", color="C1")
        ax2.set_xlim(0, max(0.01, 1.5 * float(ds.exceed_filling.max())))
        ax2.legend(loc="lower left", fontsize=8)
        sub = (
            f"wall friction cov {ds.attrs['cov']:g}, correlation length "
            f"{ds.attrs['correlation_length_m']:g} m, {int(ds.attrs['realizations'])} realizations"
        )
    else:
        sub = "deterministic"
    ax.invert_yaxis()
    ax.set_xlabel("horizontal wall pressure  [kPa]")
    ax.set_ylabel("depth z  [m]")
    ax.legend(loc="upper right", fontsize=8)
    ax.set_title(f"{ds.attrs['scene_name']}: EN 1991-4 filling loads; {sub}", fontsize=9)
    fig.tight_layout()
    return _save(fig, out)


def sde_accuracy(ds: xr.Dataset, out) -> list[Path]:
    """Stochastic Janssen equation (benchmarks/sde_accuracy.py): strong and weak errors of
    EM and Milstein against dy and against seconds, and the Monte Carlo standard error
    against seconds as realizations grow."""
    import numpy as np

    fig, axes = plt.subplots(1, 3, figsize=(16, 4.5))
    styles = {"euler": "o-", "milstein": "s--"}
    for i, noise in enumerate(ds.noise.values):
        for scheme, st in styles.items():
            d = ds.sel(noise=noise, scheme=scheme)
            for ax, x in ((axes[0], d.dy), (axes[1], d.seconds)):
                ax.loglog(
                    x, d.strong, st, color=f"C{2 * i}", ms=4, label=f"{noise}, {scheme}: strong"
                )
                ax.loglog(
                    x,
                    np.abs(d.weak_mean),
                    st,
                    color=f"C{2 * i + 1}",
                    ms=4,
                    label=f"{noise}, {scheme}: weak (mean)",
                )
    for ax, xl in ((axes[0], "dy  [D]"), (axes[1], "seconds (1 core)")):
        ax.set_xlabel(xl)
        ax.set_ylabel(r"error at $y = Y$  [$\rho g D$]")
        ax.legend(fontsize=6)
    axes[0].set_title("error against step size")
    axes[1].set_title(f"error against time ({int(ds.attrs['paths'])} paths)")
    ax = axes[2]
    ax.loglog(ds.mc_seconds, ds.mc_se_mean, "o-", label="SE of the mean")
    ax.loglog(ds.mc_seconds, ds.mc_error_mean, "o:", label="|mean - exact|")
    ax.loglog(ds.mc_seconds, ds.mc_se_std, "s-", label="SE of the std")
    ax.loglog(ds.mc_seconds, ds.mc_error_std, "s:", label="|std - exact|")
    for n, t, e in zip(
        ds.realizations.values, ds.mc_seconds.values, ds.mc_se_mean.values, strict=True
    ):
        ax.annotate(f"N={n}", (t, e), fontsize=7)
    ax.set_xlabel("seconds (1 core)")
    ax.set_ylabel(r"$\rho g D$")
    ax.set_title(f"Monte Carlo error: {ds.attrs['mc_seconds_per_digit']:.0f}x time per digit")
    ax.legend(fontsize=7)
    fig.suptitle("What accuracy costs: the stochastic Janssen equation")
    fig.tight_layout()
    return _save(fig, out)


def qmodel_distribution(ds: xr.Dataset, out) -> list[Path]:
    """The q-model's P(v) at several depths (a ``distribution`` product of one run keeping
    several layers), on a log axis, with the mean-field law; and its variance against depth
    with the mean-field 1/N, bars 2 SE."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 4.8))
    n_layers = ds.sizes["y"]
    for i in range(n_layers):
        d = ds.isel(y=i)
        keep = d.density.values > 0
        ax.semilogy(
            d.v.values[keep], d.density.values[keep], "o-", ms=3, lw=1, color=f"C{i % 10}",
            label=f"D = {int(d.layer)}: tail rate {float(d.tail_rate):.2f} ± "
            f"{float(d.tail_rate_se):.2f}",
        )  # fmt: skip
    if "mean_field" in ds:
        rate = ds.attrs["mean_field_tail_rate"]
        label = f"mean field (tail-fit rate {rate:.2f})"
        ax.semilogy(ds.v, ds.mean_field, "k--", lw=1.5, label=label)
    ax.set_xlabel("v = w / mean w")
    ax.set_ylabel("P(v)")
    ax.set_ylim(1e-5, 2)
    ax.legend(fontsize=7)
    a = ds.attrs
    ax.set_title(
        f"q-model, L = {a.get('lattice_width')}, N = {a.get('neighbours')}, "
        f"{a.get('q_distribution')} q, {a['realizations']} realizations"
    )
    layers = ds.layer.values
    bx.errorbar(layers, ds.variance, yerr=2 * ds.variance_se, fmt="o-", capsize=3,
                label="variance of v (2 SE)")  # fmt: skip
    if "mean_field_variance" in ds.attrs:
        bx.axhline(ds.attrs["mean_field_variance"], color="k", ls="--", label="mean field 1/N")
    bx.set_xscale("log")
    bx.set_xlabel("depth D [layers]")
    bx.set_ylabel("Var v")
    bx.legend(fontsize=8)
    bx.set_title("the variance approaches 1/N slowly from below")
    fig.tight_layout()
    return _save(fig, out)


def _pdf_of_v(d: xr.Dataset):
    """(v, P(v)) of a distribution product at one depth: from the standardized histogram
    when the spread is small (the fixed v bins would hold it in one bin)."""
    sd = float(d.variance) ** 0.5
    if sd < 0.2:
        return 1.0 + sd * d.z.values, d.density_z.values / sd
    return d.v.values, d.density.values


def distribution_contrast(datasets: list[xr.Dataset], labels, title, out) -> list[Path]:
    """The paper's contrast: continuum and q-model distributions of the load over its mean
    at the bottom, (a) as v - 1 and (b) standardized, on log axes; the Gaussian-against-Gamma
    test in the legend."""
    import numpy as np

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(13, 4.8))
    for i, (ds, lab) in enumerate(zip(datasets, labels, strict=True)):
        d = ds.isel(y=-1)
        v, p = _pdf_of_v(d)
        keep = p > 0
        p_text = f"{float(d.lr_pvalue):.2g}" if np.isfinite(float(d.lr_pvalue)) else "n/a"
        text = f"{lab}: std {float(d.variance) ** 0.5:.3g}, Gaussian vs Gamma p = {p_text}"
        ax.semilogy(v[keep] - 1.0, p[keep], "o-", ms=3, lw=1, color=f"C{i}", label=text)
        zk = d.density_z.values > 0
        bx.semilogy(d.z.values[zk], d.density_z.values[zk], "o-", ms=3, lw=1, color=f"C{i}",
                    label=lab)  # fmt: skip
    z = np.linspace(-5, 8, 200)
    bx.semilogy(z, np.exp(-0.5 * z * z) / np.sqrt(2 * np.pi), "k--", lw=1, label="Gaussian")
    ax.set_xlabel("(s - mean) / mean")
    ax.set_ylabel("probability density")
    ax.set_xlim(-1.05, 4.5)
    ax.set_ylim(1e-4, None)
    ax.legend(fontsize=7)
    ax.set_title("normalized to the mean: the continuum is a narrow peak")
    bx.set_xlabel("(s - mean) / std")
    bx.set_ylim(1e-5, 1)
    bx.legend(fontsize=8)
    bx.set_title("standardized: a Gaussian is the dashed parabola, an exponential a line")
    fig.suptitle(title or "Continuum against q-model")
    fig.tight_layout()
    return _save(fig, out)


# Mueth, Jaeger & Nagel (1998), Phys. Rev. E 57, 3164: P(f) = a (1 - b exp(-f^2)) exp(-beta f)
# for f the force over its mean, with these values as recalled (not checked against the text)
MUETH_BETA, MUETH_B = 1.5, 0.75


def mueth_fit(f):
    """The empirical law of Mueth et al. (1998), normalized on f >= 0."""
    import numpy as np

    g = np.linspace(0, 40, 40001)
    shape = (1 - MUETH_B * np.exp(-g * g)) * np.exp(-MUETH_BETA * g)
    norm = np.trapezoid(shape, g)
    return (1 - MUETH_B * np.exp(-f * f)) * np.exp(-MUETH_BETA * f) / norm


def short_bin(datasets: list[xr.Dataset], labels, title, out) -> list[Path]:
    """The short bin of Mueth et al. (1998): the distribution of bottom loads over their
    mean from the continuum (random friction, random density) and the q-model with walls,
    beside the published empirical law."""
    import numpy as np

    fig, ax = plt.subplots(figsize=(7.5, 5))
    for i, (ds, lab) in enumerate(zip(datasets, labels, strict=True)):
        d = ds.isel(y=-1)
        v, p = _pdf_of_v(d)
        keep = p > 0
        rate = float(d.tail_rate)
        tail = f", tail rate {rate:.2f} ± {float(d.tail_rate_se):.2f}" if np.isfinite(rate) else ""
        ax.semilogy(v[keep], p[keep], "o-", ms=3, lw=1, color=f"C{i}",
                    label=f"{lab}: std {float(d.variance) ** 0.5:.3g}{tail}")  # fmt: skip
    f = np.linspace(0, 6, 300)
    fit = f"Mueth et al. 1998: (1 - {MUETH_B} e^(-f²)) e^(-{MUETH_BETA} f)"
    ax.semilogy(f, mueth_fit(f), "k--", lw=1.5, label=fit)
    ax.set_xlabel("f = bottom load / its mean")
    ax.set_ylabel("P(f)")
    ax.set_ylim(1e-4, 50)
    ax.set_xlim(0, 6)
    ax.legend(fontsize=7)
    ax.set_title(title or "Short bin: bottom loads")
    fig.tight_layout()
    return _save(fig, out)


def round_bins(ds: xr.Dataset, out) -> list[Path]:
    """Round bins beside the plane slot (study round-bins): the deterministic centreline
    and wall stresses against depth, the cross-section mean against Janssen, Figure 5's
    amplitude against zeta and ell, and the wheat silo's wall pressure beside EN 1991-4."""
    fig, axes = plt.subplots(2, 3, figsize=(17, 9.5))
    styles = {"plane": "-", "axisymmetric": "--"}
    for i, wall in enumerate(ds.wall.values):
        for g in ds.geometry.values:
            d = ds.sel(wall=wall, geometry=g)
            y = d.depth_y
            lab = f"{wall}, {'round' if g == 'axisymmetric' else 'plane'}"
            axes[0, 0].plot(y, d.centre_zz, f"C{i}", ls=styles[g], lw=1, label=lab)
            axes[0, 1].plot(y, d.wall_rr, f"C{i}", ls=styles[g], lw=1, label=f"{lab}: s_rr")
            axes[0, 1].plot(y, d.wall_rz, f"C{i + 2}", ls=styles[g], lw=1, label=f"{lab}: s_rz")
            axes[0, 2].plot(y, d.mean_zz, f"C{i}", ls=styles[g], lw=1, label=lab)
            axes[0, 2].plot(y, d.janssen_zz, "k", ls=":", lw=0.8)
    axes[0, 0].set_title("centreline sigma_zz (phi 30, delta 15)")
    axes[0, 1].set_title("wall sigma_rr and sigma_rz")
    axes[0, 2].set_title(
        "cross-section mean sigma_zz; dotted: Janssen, K = "
        + ", ".join(f"{float(v):.2f}" for v in ds.K_implied.values.ravel()),
        fontsize=9,
    )
    for ax in axes[0]:
        ax.set_xlabel("depth y  [D]")
        ax.set_ylabel("stress  [rho g D]")
        ax.legend(fontsize=7)
    for i, wall in enumerate(ds.wall.values):
        for g in ds.geometry.values:
            d = ds.sel(wall=wall, geometry=g)
            lab = f"{wall}, {'round' if g == 'axisymmetric' else 'plane'}"
            axes[1, 0].errorbar(d.zeta, d.amp_zeta, yerr=2 * d.amp_zeta_se, fmt="o",
                                color=f"C{i}", ls=styles[g], capsize=3, label=lab)  # fmt: skip
            axes[1, 1].errorbar(d.ell, d.amp_ell, yerr=2 * d.amp_ell_se, fmt="o",
                                color=f"C{i}", ls=styles[g], capsize=3, label=lab)  # fmt: skip
    axes[1, 0].set_xlabel("zeta (node-wise internal and wall friction)")
    axes[1, 1].set_xlabel("correlation length ell  [D] (zeta 0.1)")
    axes[1, 1].set_xscale("log")
    for ax in axes[1, :2]:
        ax.set_ylabel("Fig. 5 amplitude (std), bars 2 SE")
        ax.legend(fontsize=7)
    ax = axes[1, 2]
    z = ds.z
    for j, case in enumerate(ds.load_case.values):
        ax.plot(ds.wheat_p_hf.sel(load_case=case), z, f"C{j}", lw=1,
                label=f"EN 1991-4 p_hf, {case} (K {float(ds.K_code[j]):.3f})")  # fmt: skip
    ax.plot(ds.wheat_wall, z, "k", lw=2, label="round solution, wall s_rr (active, Coulomb)")
    ax.invert_yaxis()
    ax.set_xlabel("wall normal pressure  [kPa]")
    ax.set_ylabel("z  [m]")
    ax.set_title("wheat silo d 6 m, h 24 m", fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(fig, out)
