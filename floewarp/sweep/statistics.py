"""Sweep statistics: per-cell regime probabilities and f_col / V_col statistics over the
replicates, reduced from the per-case tables (nothing here runs a simulation; the ΔSurge/s0
predictor, which does, is ``runner.solitary_surge_predictor``)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..cases import INPUT_COLUMNS
from ..validity import VIOLATIONS, outside_domain
from .config import SweepConfig

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def cell_statistics(cases: pd.DataFrame, cell_inputs=()) -> pd.DataFrame:
    """Per-cell statistics: p_I, p_II, p_III (fractions of replicates in each regime), p_failed,
    n_collisions_mean, f_col and v_col_mean: mean, std and quantiles q05..q95 over the replicates
    (V_col over replicates with collisions); p_rafted and p_overwash (fractions of the replicates
    that rafted, that were overwashed) and raft_time_fraction's mean and quantiles. ``cell_inputs``: further input columns that are
    constant within a cell (the sweep's other axes and fixed values), copied to the table."""
    ok = cases[cases["regime"].notna()]
    grouped = ok.groupby("cell")
    table = pd.DataFrame(index=pd.Index(np.sort(cases["cell"].unique()), name="cell"))
    first = cases.groupby("cell").first()
    for column in ("a_over_s0", "wavelength_over_D", "frequency", "wavelength", "amplitude", *cell_inputs):
        table[column] = first[column]
    counts = cases.groupby("cell").size()
    table["replicates"] = counts
    for regime in ("I", "II", "III"):
        table[f"p_{regime}"] = (ok["regime"] == regime).groupby(ok["cell"]).sum().reindex(table.index, fill_value=0) / counts
    table["p_failed"] = 1 - grouped.size().reindex(table.index, fill_value=0) / counts
    table["n_collisions_mean"] = grouped["n_collisions"].mean()
    for column in ("f_col", "v_col_mean"):
        values = ok.groupby("cell")[column]
        table[f"{column}_mean"] = values.mean()
        table[f"{column}_std"] = values.std()
        for q in QUANTILES:
            table[f"{column}_q{round(q * 100):02d}"] = values.quantile(q)
    table["relative_surge_mean"] = grouped["relative_surge"].mean()
    # Rafting and overwash (disks without barriers; zero with them), over the replicates that ran.
    table["p_rafted"] = grouped["rafted"].mean()
    table["p_overwash"] = grouped["overwash"].mean()
    table["raft_time_fraction_mean"] = grouped["raft_time_fraction"].mean()
    for q in QUANTILES:
        table[f"raft_time_fraction_q{round(q * 100):02d}"] = grouped["raft_time_fraction"].quantile(q)
    # Where the physics holds, over every replicate (a failed one included: its domain is its inputs').
    table["steepness_max"] = cases.groupby("cell")["steepness"].max()
    flags = pd.DataFrame({**{f"cases_{violation}": outside_domain(cases["domain"], violation) for violation in VIOLATIONS},
                          "cases_outside_domain": outside_domain(cases["domain"])}, index=cases.index)
    for column, counts in flags.groupby(cases["cell"]).sum().items():
        table[column] = counts.astype(np.int64)
    return table


def cell_inputs(config: SweepConfig) -> list[str]:
    """Input columns constant within a cell other than the wave itself: axes and fixed values."""
    wave = {"frequency", "wavelength", "amplitude", "a_over_s0", "wavelength_over_D"}
    return [name for name in list(config.axes) + list(config.fixed) if name in INPUT_COLUMNS and name not in wave]
