"""The pair forcing against the paper (issue 28 §3): Table I's 22 conditions and the tuned forces of Sec. V.

1. **Table I** under each forcing, as a user would run it: the paper's hand-set inputs
   (``floewarp.paper_cases``) and the shipped calibration's (``floewarp.calibrated_paper_cases``,
   slope), each under "slope", "potential" (M_d = 'auto') and "pair" (M_s, M_d from the pair
   table; the calibration's t_s, β, phase, c_d, ε, K, C shared, its M_d and M_s dropped): regimes
   right against the paper's observed ones, and f_col and V_col against the measured values; and
   each forcing on its own shipped calibration (the wave shared, the floe's parameters its own).
2. **The paper's tuned forces** (Sec. V, DESIGN.md): at the three tests with published M_d and
   M_s, the pair's per-disk drifts D₁ = M_d − M_s, D₂ = M_d + M_s beside the tuned ones, and the
   mean separation the pair forcing gives against Fig. 13's 34 mm and 210 mm.
3. **Short steep waves without barriers** (the barrier-free campaign's set-up, without its data):
   contacts and rafting under each forcing.
4. **Where the interaction is taken**: the pair forcing follows the running-mean gap by default;
   held instead at the rest gap s0, or at the mean gap the following run kept (``pair_gap``), how
   much the tables move.

    python studies/pair_validation.py            # ~1 min on 2 cores
    python studies/pair_validation.py --quick    # Table I with the paper's inputs only
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

import floewarp
from floewarp import calibration

#: Sec. V's tuned tests (DESIGN.md): (frequency [Hz], a/s0, M_d [N], M_s [N], Fig. 13's mean separation [m] or NaN).
TUNED = {"fig13_1.4Hz": (1.4, 0.5, 0.005, 0.002, 0.034), "fig13_1.5Hz": (1.5, 1.0, 0.085, 0.03, 0.210),
         "fig14_1.4Hz": (1.4, 1.0, 0.055, 0.007, np.nan)}


def table_one(cases: pd.DataFrame, forcing: str | None) -> pd.DataFrame:
    """The 22 conditions under ``forcing`` (None: as the cases give it): the comparison with the
    paper, one row each."""
    if forcing is None:
        pass
    elif forcing == "pair":
        cases = cases.assign(forcing="pair", M_s=0.0, M_d=0.0)
    elif forcing == "potential":
        cases = cases.assign(forcing="potential", M_d="auto", M_s=0.0)
    else:
        cases = cases.assign(forcing="slope")
    summary = floewarp.simulate(cases).summary
    table = floewarp.compare_with_paper(summary)
    table["drift_force_1"], table["drift_force_2"] = summary["drift_force_1"], summary["drift_force_2"]
    table["separation_mean"] = summary["separation_mean"]
    return table


def skill(table: pd.DataFrame) -> dict:
    """Regimes right against the observed ones, and the mean relative f_col and V_col errors over
    the regime II conditions the model also puts in regime II."""
    observed = table["paper_regime"]
    both = (observed == "II") & (table["model_regime"] == "II")
    with np.errstate(invalid="ignore", divide="ignore"):
        f_error = (abs(table["f_col"] - table["paper_f_col"]) / table["paper_f_col"])[both]
        v_error = (abs(table["v_col_mean"] - table["paper_v_col"]) / table["paper_v_col"])[both]
    return {"regimes_right": int((table["model_regime"] == observed).sum()), "of": len(table),
            "f_col_error_%": round(100 * float(f_error.mean()), 1), "v_col_error_%": round(100 * float(v_error.mean()), 1),
            "compared": int(both.sum())}


def tuned_forces() -> pd.DataFrame:
    """Sec. V's tuned M_d, M_s beside the pair's per-disk drifts, and the separations."""
    rows = []
    for label, (frequency, a_over_s0, m_d, m_s, separation) in TUNED.items():
        base = floewarp.grid(frequency=[frequency], a_over_s0=[a_over_s0])
        tuned = floewarp.simulate(base.assign(M_d=m_d, M_s=m_s)).summary.iloc[0]
        pair = floewarp.simulate(base.assign(forcing="pair")).summary.iloc[0]
        rows.append({"test": label, "frequency": frequency, "a_over_s0": a_over_s0,
                     "tuned_D1_N": m_d - m_s, "tuned_D2_N": m_d + m_s, "pair_D1_N": pair["drift_force_1"],
                     "pair_D2_N": pair["drift_force_2"], "paper_separation_mm": 1000 * separation,
                     "tuned_separation_mm": 1000 * tuned["separation_mean"],
                     "pair_separation_mm": 1000 * pair["separation_mean"], "pair_collisions": pair["n_collisions"],
                     "tuned_collisions": tuned["n_collisions"]})
    return pd.DataFrame(rows).set_index("test")


def gap_choice(cases: pd.DataFrame) -> pd.DataFrame:
    """The pair forcing three ways: following the running-mean gap (the default), its interaction
    held at the rest gap s0 (pair_gap = s0), and held at the gap the following run kept on average
    (pair_gap = its steady mean separation)."""
    cases = cases.assign(forcing="pair", M_s=0.0, M_d=0.0)
    following = floewarp.simulate(cases).summary
    rest = floewarp.simulate(cases.assign(pair_gap=following["s0"].to_numpy())).summary
    mean_gap = following["separation_mean"].clip(lower=0.0).fillna(following["s0"])
    held = floewarp.simulate(cases.assign(pair_gap=mean_gap.to_numpy())).summary
    table = pd.DataFrame({"s0_mm": 1000 * following["s0"], "mean_gap_mm": 1000 * mean_gap})
    for name, summary in (("follow", following), ("rest", rest), ("held", held)):
        table[f"regime_{name}"] = summary["regime"]
        table[f"n_{name}"] = summary["n_collisions"]
        table[f"v_col_{name}"] = summary["v_col_mean"]
    return table


def short_steep_waves() -> pd.DataFrame:
    """The lab disks without barriers in the barrier-free campaign's short, steep waves (its set-up
    without its data: h 0.5 m, s0 30 mm, λ/D 1.2-1.4, ka 0.2-0.34, 60 s) under the three forcings:
    contacts, rafting and the pair's mean gap."""
    rows = [dict(wavelength=0.4 * ratio, amplitude=steepness * 0.4 * ratio / (2 * np.pi), depth=0.5, s0=0.03,
                 edge_barrier=False, duration=60.0, wavelength_over_D=ratio, ka=steepness)
            for ratio in (1.2, 1.3, 1.4) for steepness in (0.2, 0.27, 0.34)]
    base = pd.DataFrame(rows)
    table = base[["wavelength_over_D", "ka"]].copy()
    cases = base.drop(columns=["wavelength_over_D", "ka"])
    for forcing in ("slope", "potential", "pair"):
        summary = floewarp.simulate(cases.assign(forcing=forcing, M_d="auto" if forcing == "potential" else 0.0)).summary
        table[f"contacts_{forcing}"] = summary["n_collisions"].to_numpy()
        table[f"rafting_{forcing}"] = summary["n_rafting"].to_numpy()
        if forcing == "pair":
            table["pair_mean_gap_mm"] = 1000 * summary["separation_mean"].to_numpy()
    return table


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="Table I with the paper's inputs only")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/pair_validation.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    pd.set_option("display.width", 200)
    inputs = {"paper inputs": floewarp.paper_cases()}
    if not args.quick:
        inputs["calibrated (slope)"] = floewarp.calibrated_paper_cases(forcing="slope")
    rows = []
    for name, cases in inputs.items():
        for forcing in ("slope", "potential", "pair"):
            rows.append({"inputs": name, "forcing": forcing, **skill(table_one(cases, forcing))})
    if not args.quick:
        # Each forcing on its own calibration: the wave (t_s, beta, phase) is slope's for all,
        # the floe's parameters each forcing's own (floewarp.calibration, shared_wave).
        for forcing in calibration.shipped_forcings():
            own = floewarp.calibrated_paper_cases(forcing=forcing)
            rows.append({"inputs": "calibrated (its own)", "forcing": forcing, **skill(table_one(own, None))})
    print("\nTable I, 22 conditions: regimes against the observed; f_col, V_col errors over regime II cases both call II")
    print(pd.DataFrame(rows).to_string(index=False))
    if args.quick:
        return
    print("\nSec. V's tuned forces beside the pair's drifts (D1 = M_d - M_s on the up-wave disk, D2 = M_d + M_s)")
    print(tuned_forces().to_string(float_format="%.4g"))
    print("\nShort steep waves without barriers (the barrier-free campaign's set-up): contacts and rafting")
    print(short_steep_waves().to_string(index=False, float_format="%.3g"))
    print("\nThe pair forcing following the mean gap (default), held at the rest gap, held at the mean gap kept")
    choice = gap_choice(floewarp.paper_cases())
    print(choice.to_string(float_format="%.4g"))
    for name in ("rest", "held"):
        same = (choice["regime_follow"] == choice[f"regime_{name}"]).sum()
        counts = (choice["n_follow"] == choice[f"n_{name}"]).sum()
        both = choice["v_col_follow"].notna() & choice[f"v_col_{name}"].notna()
        change = (abs(choice[f"v_col_{name}"] - choice["v_col_follow"]) / choice["v_col_follow"])[both]
        print(f"{name}: regimes as following in {same} of {len(choice)}, collision counts in {counts}, "
              f"V_col {100 * change.mean():.1f} % from following on average (largest {100 * change.max():.1f} %)")


if __name__ == "__main__":
    main()
