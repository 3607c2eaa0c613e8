"""Validation against the paper: the 22 conditions, Figs. 10–13, and a sensitivity study.

``run_validation`` writes a table of the paper's reported regimes and numbers beside the
model's (CSV and Parquet) and the figures, and returns the tables. Tolerances are the
model–data differences the paper itself reports for its basic model (Sec. IV B); they are facts
about the paper and live in ``floewarp.paper``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from . import figures
from .calibration import calibrated_paper_cases, preferred_forcing, shipped_forcings
from .cases import INPUT_COLUMNS
from .engine import simulate
from .paper import (F_COL_TOLERANCE, FIG10_CASE, FIG10_F_COL, FIG10_TOLERANCE, SEPARATION_TOLERANCE, V_COL_TOLERANCE,
                    extended_cases, paper_cases, within_stated_range)
from .schema import DERIVED_COLUMNS, EVENT_COLUMNS, SUMMARY_OUTPUT_COLUMNS, VALIDATION_COLUMNS
from .tables import write_table

def compare_with_paper(summary: pd.DataFrame) -> pd.DataFrame:
    """Paper against model for the 22 conditions: one row per condition.

    Columns: frequency [Hz], wavelength_over_D, a_over_s0 (the measured a_m over s0, as in every
    summary), paper_a_over_s0 (the paper's nominal 0.5, 1, 2 from the target amplitude), paper_regime (observed),
    paper_model_regime, model_regime, regime_ok (model regime equals the paper's basic model),
    f_col [Hz] and paper_f_col_min/max, f_col_ok, v_col_mean [m/s] and paper_v_col_min/max,
    v_col_ok (regime II conditions only, within the stated ranges widened by the paper's own
    model error), and agreement (Fig. 12 class: model regime against the observed regime).
    """
    table = pd.DataFrame(index=summary.index)
    table["frequency"] = summary["frequency"]
    table["wavelength_over_D"] = summary["wavelength_over_D"]
    table["a_over_s0"] = summary["a_over_s0"]
    table["paper_a_over_s0"] = summary["paper_a_over_s0"]
    table["paper_regime"] = summary["paper_regime"]
    table["paper_model_regime"] = summary["paper_model_regime"]
    table["model_regime"] = summary["regime"]
    table["n_collisions"] = summary["n_collisions"]
    table["regime_ok"] = summary["regime"] == summary["paper_model_regime"]
    regime_ii = summary["paper_regime"] == "II"
    for name, value, low, high, tolerance in (
        ("f_col", summary["f_col"], summary["paper_f_col_min"], summary["paper_f_col_max"], F_COL_TOLERANCE),
        ("v_col", summary["v_col_mean"], summary["paper_v_col_min"], summary["paper_v_col_max"], V_COL_TOLERANCE),
    ):
        table[name if name == "f_col" else "v_col_mean"] = value
        table[f"paper_{name}_min"] = low
        table[f"paper_{name}_max"] = high
        table[f"{name}_ok"] = np.where(regime_ii, within_stated_range(value, low, high, tolerance), np.nan)
    table["paper_f_col"] = summary["paper_f_col"]
    table["paper_v_col"] = summary["paper_v_col"]
    table["agreement"] = np.where(summary["regime"] == summary["paper_regime"], "regime agrees", "regime differs")
    return table


def compare_extended(summary: pd.DataFrame) -> pd.DataFrame:
    """Sec. V checks: separation within 15 %, midpoint, and regime against the paper's extended model."""
    table = summary[["frequency", "a_over_s0", "M_d", "M_s", "c_d", "paper_regime", "paper_extended_regime",
                     "regime", "n_collisions", "separation_mean", "paper_separation", "midpoint_drift",
                     "paper_midpoint"]].copy()
    table["separation_ok"] = np.where(
        np.isfinite(table["paper_separation"]),
        np.abs(table["separation_mean"] / table["paper_separation"] - 1) <= SEPARATION_TOLERANCE, np.nan)
    table["regime_ok"] = table["regime"] == table["paper_extended_regime"]
    return table


def sensitivity_cases(quick: bool = False) -> pd.DataFrame:
    """Paper conditions, the Fig. 10 case and the Fig. 13 extended cases, repeated over one-at-a-time
    changes of the envelope from its defaults: t_s in 1–20 s, β in 1–3, φ₀ in [0, 2π)."""
    base = pd.concat([paper_cases(), extended_cases().loc[["fig13a_extended", "fig13b_extended"]],
                      pd.DataFrame([FIG10_CASE], index=["fig10"])])
    for name in ("c_d", "M_d", "M_s", "t_s", "beta", "phase"):
        default = INPUT_COLUMNS[name].default
        base[name] = base[name].fillna(default) if name in base else default
    axes = {
        "t_s": np.array([1, 1.5, 2, 2.5, 3, 4, 5, 7, 10, 15, 20.0]),
        "beta": np.linspace(1, 3, 9),
        "phase": np.linspace(0, 2 * np.pi, 17)[:-1],
    }
    if quick:
        axes = {name: values[:: 3] for name, values in axes.items()}
    frames = []
    for name, values in axes.items():
        for value in values:
            frame = base.copy()
            frame[name] = value
            frame["paper_sensitivity_axis"] = name
            frame["paper_sensitivity_value"] = value
            frame["paper_condition"] = frame.index
            frame.index = [f"{label}|{name}={value:.4g}" for label in base.index]
            frames.append(frame)
    return pd.concat(frames)


def sensitivity_summary(summary: pd.DataFrame) -> pd.DataFrame:
    """Per (axis, value): fraction of the 22 regimes matching the paper's basic model, the Fig. 10
    f_col [Hz], and the Fig. 13 steady separations [m]."""
    rows = []
    for (axis, value), group in summary.groupby(["paper_sensitivity_axis", "paper_sensitivity_value"]):
        conditions = group[group["paper_model_regime"].notna()]
        by_label = group.set_index("paper_condition")
        rows.append({
            "axis": axis, "value": value,
            "regime_match_fraction": float((conditions["regime"] == conditions["paper_model_regime"]).mean()),
            "fig10_f_col": by_label.loc["fig10", "f_col"],
            "fig13a_separation": by_label.loc["fig13a_extended", "separation_mean"],
            "fig13b_separation": by_label.loc["fig13b_extended", "separation_mean"],
            "fig13b_midpoint": by_label.loc["fig13b_extended", "midpoint_drift"],
        })
    return pd.DataFrame(rows)


def run_validation(out_dir="floewarp-output/validate", device="cpu", quick=False, progress=print) -> dict:
    """Run the paper validation and write tables and figures to ``out_dir``.

    Returns dict(conditions=..., extended=..., fig10=..., sensitivity=..., files=[paths]).
    ``quick`` thins the sensitivity sweep. ``progress`` receives one line per stage.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    started = time.perf_counter()

    progress(f"[1/4] the 22 conditions of Table I on {device}, with the tuned and with the calibrated inputs")
    conditions = simulate(paper_cases(), device=device)
    table = compare_with_paper(conditions.summary)
    # The same conditions with every unmeasured input from the calibration (docs/calibration.md),
    # under each forcing that has a shipped calibration; calibrated_* is the one floewarp.calibrated
    # chooses by held-out skill.
    table["observed_regime_ok"] = table["model_regime"] == table["paper_regime"]
    preferred = preferred_forcing()
    for forcing in shipped_forcings():
        calibrated = compare_with_paper(simulate(calibrated_paper_cases(forcing=forcing), device=device).summary)
        for name in ("model_regime", "regime_ok", "f_col", "f_col_ok", "v_col_mean", "v_col_tracked_mean", "v_col_ok"):
            if name in calibrated:
                table[f"{forcing}_calibrated_{name}"] = calibrated[name]
        table[f"{forcing}_calibrated_observed_regime_ok"] = calibrated["model_regime"] == table["paper_regime"]
    for name in ("model_regime", "regime_ok", "f_col", "f_col_ok", "v_col_mean", "v_col_tracked_mean", "v_col_ok",
                 "observed_regime_ok"):
        if f"{preferred}_calibrated_{name}" in table:
            table[f"calibrated_{name}"] = table[f"{preferred}_calibrated_{name}"]
    table["calibrated_forcing"] = preferred

    progress("[2/4] Fig. 10 (c_d = 0.005, 0.05) and the extended model of Sec. V")
    fig10_cases = pd.DataFrame([{**FIG10_CASE, "c_d": c_d} for c_d in FIG10_F_COL], index=["fig10_cd0.005", "fig10_cd0.05"])
    fig10 = simulate(fig10_cases, device=device, trajectories=True)
    fig10_table = fig10.summary[["c_d", "n_collisions", "f_col", "v_col_mean", "regime"]].copy()
    fig10_table["paper_f_col"] = list(FIG10_F_COL.values())
    fig10_table["f_col_ok"] = np.abs(fig10_table["f_col"] / fig10_table["paper_f_col"] - 1) <= FIG10_TOLERANCE
    extended_input = extended_cases()
    # Fig. 13(a)'s grey curve: the basic model of the same test (its catalogue drag).
    basic_twin = extended_input.loc[["fig13a_extended"]].assign(M_d=0.0, M_s=0.0, c_d=conditions.summary.loc["a10_f1.4", "c_d"])
    basic_twin.index = ["fig13a_basic"]
    extended = simulate(pd.concat([extended_input, basic_twin]), device=device, trajectories=True)
    extended_table = compare_extended(extended.summary.loc[extended_input.index])

    progress("[3/4] sensitivity to the envelope: t_s, beta, phase")
    sensitivity = simulate(sensitivity_cases(quick), device=device)
    sensitivity_table = sensitivity_summary(sensitivity.summary)

    progress("[4/4] tables and figures")
    files = []
    schemas = (VALIDATION_COLUMNS, SUMMARY_OUTPUT_COLUMNS, DERIVED_COLUMNS, INPUT_COLUMNS)
    for name, frame in (("validation_conditions", table), ("validation_fig10", fig10_table),
                        ("validation_extended", extended_table), ("validation_sensitivity", sensitivity_table),
                        ("summary_conditions", conditions.summary)):
        files += write_table(frame, out, name, name, schemas)
    files += write_table(conditions.events, out, "events_conditions", "events", (EVENT_COLUMNS,), index=False)
    files += figures.write_validation_figures(out, table, fig10, extended, sensitivity_table)
    progress(f"done in {time.perf_counter() - started:.1f} s")
    return dict(conditions=table, extended=extended_table, fig10=fig10_table, sensitivity=sensitivity_table,
                files=files)
