"""How the catalogue's per-test drag coefficients (floewarp.paper.TUNED_DRAG) were chosen.

The paper tunes c_d per test (Sec. III C) and prints only c_d = 0.005 for f = 1 Hz, a/s0 = 1
(Fig. 10b). For each regime II test this script scans c_d over 1e-4..0.1 (25 log-spaced
values) with the default envelope, scores each run against what the paper reports (f_col
within the measured range of that amplitude, ±10 % allowed; V_col within the range, ±25 %;
printed values where there are any), and keeps the best value within a factor 10 of the
trend law ``drag_catalogue`` (Fig. 10c), the one nearest the trend among near-ties.

    python studies/calibrate_drag.py [--quick]
"""

import argparse
import sys

import numpy as np
import pandas as pd

import floewarp
from floewarp.paper import TUNED_DRAG, drag_catalogue, paper_cases


def outside(value, low, high):
    return np.where(value < low, (low - value) / low, np.where(value > high, (value - high) / high, 0.0))


def score(summary):
    """Penalty of each run: distance outside the paper's ranges and from printed values, scaled
    by the tolerances (10 % f_col, 25 % V_col); 10 for a wrong regime; 50 for no collision."""
    penalty = (outside(summary["f_col"], summary["paper_f_col_min"], summary["paper_f_col_max"]) / 0.1
               + outside(summary["v_col_mean"], summary["paper_v_col_min"], summary["paper_v_col_max"]) / 0.25)
    printed_v = np.where(np.isfinite(summary["paper_v_col"]), np.abs(summary["v_col_mean"] / summary["paper_v_col"] - 1) / 0.25, 0)
    printed_f = np.where(summary["paper_f_col"] > 0, np.abs(summary["f_col"] / summary["paper_f_col"] - 1) / 0.1, 0)
    penalty = penalty + printed_v + printed_f + 10.0 * (summary["regime"] != summary["paper_model_regime"])
    return np.nan_to_num(penalty, nan=50.0)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="9 drag values instead of 25")
    args = parser.parse_args()
    print(f"reproduce: python studies/calibrate_drag.py {' '.join(sys.argv[1:])}".strip())
    base = paper_cases()
    base = base[base["paper_regime"] == "II"]
    drags = np.logspace(-4, -1, 9 if args.quick else 25)
    frames = []
    for c_d in drags:
        frame = base.copy()
        frame["c_d"] = c_d
        frame["paper_condition"] = frame.index
        frame.index = [f"{label}|{c_d:.3g}" for label in base.index]
        frames.append(frame)
    summary = floewarp.simulate(pd.concat(frames)).summary
    summary["penalty"] = score(summary)
    rows = []
    for label, group in summary.groupby("paper_condition"):
        row = base.loc[label]
        trend = float(drag_catalogue(row["frequency"], row["paper_target_amplitude"]))
        allowed = group[(group["c_d"] >= trend / 10) & (group["c_d"] <= trend * 10)]
        near = allowed[allowed["penalty"] <= allowed["penalty"].min() + 0.05]
        pick = near.iloc[np.argmin(np.abs(np.log(near["c_d"] / trend)))]
        rows.append(dict(condition=label, trend_c_d=trend, tuned_c_d=pick["c_d"], penalty=pick["penalty"],
                         f_col=pick["f_col"], v_col_mean=pick["v_col_mean"],
                         catalogue_c_d=TUNED_DRAG.get((row["paper_target_amplitude"], row["frequency"]))))
    print(pd.DataFrame(rows).to_string(index=False, float_format="%.4g"))
    print("(a20_f1 keeps the paper's own c_d = 0.005 in the catalogue)")


if __name__ == "__main__":
    main()
