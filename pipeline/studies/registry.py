"""The one table of studies: ``binstress study NAME`` -> module."""

from __future__ import annotations

from . import (
    ensemble_cost,
    field_beyond,
    field_grid,
    figure_numbers,
    hopper_charts,
    loads_sweep,
    noise_grid,
    paper_claims,
    round_bins,
    sde_accuracy,
    tables,
    work_precision,
)

STUDIES = {
    m.NAME: m
    for m in (
        work_precision,
        noise_grid,
        field_grid,
        field_beyond,
        loads_sweep,
        round_bins,
        hopper_charts,
        sde_accuracy,
        ensemble_cost,
        paper_claims,
        figure_numbers,
        tables,
    )
}
