"""Same chain code, two devices: a fixed set of chains (hard, soft, periodic, open, moored,
regular and JONSWAP seas) run on each device; the tables are saved as Parquet, and --compare
sets a GPU run beside the CPU one. Collision dynamics are chaotic, so last-bit differences
between devices (fused multiply-adds, libm) grow; the report gives how far they got.

    python studies/chain_agreement.py --device cuda --out DIR     # on the GPU machine
    python studies/chain_agreement.py --compare DIR               # here: CPU run beside DIR
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp


def agreement_chains():
    return pd.DataFrame({
        "floe_count": [600, 300, 40, 7, 2], "boundary": ["periodic", "open", "periodic", "moored", "moored"],
        "contact": ["hard", "hard", "soft", "hard", "hard"], "sea": ["regular", "jonswap", "regular", "regular", "regular"],
        "hs": 0.04, "tp": 1.0, "components": 8, "concentration": [0.9, 0.95, 0.97, 0.9, 0.9],
        "diameter_spread": [0.0, 0.3, 0.1, 0.0, 0.0], "restitution": [0.8, 0.5, 1.0, 0.6, 0.6], "amplitude": 0.03,
        "t_s": 0.5, "duration": 10.0,
    }, index=["long", "jonswap", "soft", "moored7", "moored2"])


def run(device):
    result = floewarp.simulate_chains(agreement_chains(), device=device, event_capacity=2000, keep_floes=True)
    return result.summary, result.floes, result.events


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", default="floewarp-output/chain_agreement")
    parser.add_argument("--compare", help="a directory written by a run on another device")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_agreement.py {' '.join(sys.argv[1:])}".strip())
    summary, floes, events = run(args.device)
    if not args.compare:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        summary.drop(columns=["status"]).to_parquet(out / "summary.parquet")
        floes.to_parquet(out / "floes.parquet")
        events.to_parquet(out / "events.parquet")
        print(f"wrote {out}")
        return
    other = Path(args.compare)
    other_summary, other_floes, other_events = (pd.read_parquet(other / f"{n}.parquet") for n in ("summary", "floes", "events"))
    report = {}
    for label in summary.index:
        here, there = summary.loc[label], other_summary.loc[label]
        own = floes["chain"] == label
        first_here = events[events["chain"] == label].reset_index(drop=True)
        first_there = other_events[other_events["chain"] == label].reset_index(drop=True)
        n = min(len(first_here), len(first_there))
        same = (first_here["pair"][:n].to_numpy() == first_there["pair"][:n].to_numpy())
        agree = int(n if same.all() else np.argmin(same))
        report[label] = {
            "collisions": [int(here["collisions"]), int(there["collisions"])],
            "v_col_mean_relative": float(abs(here["v_col_mean"] / there["v_col_mean"] - 1)),
            "dissipated_relative": float(abs(here["dissipated_energy"] / there["dissipated_energy"] - 1))
            if there["dissipated_energy"] else 0.0,
            "events_in_the_same_order": agree,
            "time_difference_over_those": float(np.abs(first_here["t"][:agree] - first_there["t"][:agree]).max()) if agree else 0.0,
            "final_position_max_difference_m": float(np.abs(floes.loc[own, "position"].to_numpy()
                                                           - other_floes.loc[other_floes["chain"] == label, "position"].to_numpy()).max()),
        }
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
