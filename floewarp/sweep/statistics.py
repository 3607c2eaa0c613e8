"""Sweep statistics: per-cell regime probabilities and f_col / V_col statistics over the
replicates, and the ΔSurge/s0 predictor of Eq. 4 from the model's solitary-disk RAO."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..cases import INPUT_COLUMNS
from .config import SweepConfig

QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def cell_statistics(cases: pd.DataFrame, cell_inputs=()) -> pd.DataFrame:
    """Per-cell statistics: p_I, p_II, p_III (fractions of replicates in each regime), p_failed,
    n_collisions_mean, f_col and v_col_mean: mean, std and quantiles q05..q95 over the replicates
    (V_col over replicates with collisions). ``cell_inputs``: further input columns that are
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
    return table


def solitary_surge_predictor(config: SweepConfig, cells: pd.DataFrame) -> pd.Series:
    """ΔSurge/s0 of Eq. 4 per cell from the model's own solitary-disk RAO (Sec. II E, Fig. 9b):
    one disk far from the other (s0 = 50 m), c_d = 0, no mooring, at the cell's wave; then
    ΔSurge = 2 a_surge |sin(k (D + s0) / 2)| with the lab s0 (φ2 − φ1 = k (D + s0)).

    NaN where the solitary disk does not surge but drifts (steep waves: its fitted surge RAO falls
    below half the linear slope-sliding value 1/(1 + c_m)), where Eq. 4 does not apply."""
    from ..engine import simulate

    cases = pd.DataFrame({"amplitude": cells["amplitude"], "wavelength": cells["wavelength"]}, index=cells.index)
    for name in cell_inputs(config):
        cases[name] = cells[name]
    s0 = cases["s0"].to_numpy() if "s0" in cases else INPUT_COLUMNS["s0"].default
    diameter = cases["diameter"].to_numpy() if "diameter" in cases else INPUT_COLUMNS["diameter"].default
    cases = cases.assign(s0=50.0, c_d=0.0, K=0.0, C=0.0)
    from .runner import expand_devices

    device = "cpu" if (config.workers or config.scheduler) else expand_devices(config.device)[0]
    summary = simulate(cases, device=device, threads=config.threads, event_capacity=0).summary
    depth = summary["depth"]
    surge = summary["surge_rao_1"] * summary["amplitude"] / np.tanh(summary["wavenumber"] * depth)
    predictor = 2 * surge * np.abs(np.sin(summary["wavenumber"] * (diameter + s0) / 2)) / s0
    surging = summary["surge_rao_1"] >= 0.5 / (1 + summary["c_m"])
    return predictor.where(surging)


def cell_inputs(config: SweepConfig) -> list[str]:
    """Input columns constant within a cell other than the wave itself: axes and fixed values."""
    wave = {"frequency", "wavelength", "amplitude", "a_over_s0", "wavelength_over_D"}
    return [name for name in list(config.axes) + list(config.fixed) if name in INPUT_COLUMNS and name not in wave]
