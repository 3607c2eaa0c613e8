"""Chains of lab floes without edge barriers under the potential and the pair forcing (issue 28 §4).

Under the potential forcing every floe of a chain feels the waves as a floe alone; under the pair
forcing each floe's excitation and mean drift are changed by its two neighbours at their
running-mean gaps (``kernels.chain_pair``). This study runs open chains of six lab floes (D 0.4 m,
T 15 mm, 1.2 kg, free, no barriers: contacts may raft) at two rest gaps (s/D 0.05 and 0.25) over
λ/D × ka, under both forcings, and prints per condition the collisions per floe per period, the
rafting events, and how far the chain spread (its length at the end over its length at rest, less
one), with the floes' own drift forces under the pair forcing (up-wave end, middle, down-wave end).
Written to --out (Parquet + CSV, one row per chain).

    python studies/chain_pair.py            # 4 λ/D × 3 ka × 2 gaps × 2 forcings, 30 s each (~1 min on 2 cores)
    python studies/chain_pair.py --quick    # 2 λ/D × 2 ka, 15 s
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp
from floewarp.dispersion import frequency_from_wavenumber
from floewarp.tables import write_table

DIAMETER = 0.4
DEPTH = 0.83
FLOES = 6


def conditions(quick: bool) -> pd.DataFrame:
    """The chains: λ/D × ka × rest gap s/D × forcing, lab floes without barriers, open ends."""
    # Not the long waves: there free floes leave the chain at the speeds the wave's start gave
    # them (no mooring, little drag), under either forcing, and the pair's interaction is small.
    wavelengths = (1.3, 2.3) if quick else (1.3, 1.7, 2.3, 3.5)
    steepness = (0.1, 0.3) if quick else (0.1, 0.2, 0.3)
    rows = []
    for gap in (0.05, 0.25):
        for ratio in wavelengths:
            k = 2 * np.pi / (ratio * DIAMETER)
            for ka in steepness:
                for forcing in ("potential", "pair"):
                    rows.append({"label": f"s{gap:g}_l{ratio:g}_ka{ka:g}_{forcing}", "gap_over_diameter": gap,
                                 "wavelength_over_diameter": ratio, "ka": ka, "forcing": forcing,
                                 "frequency": float(frequency_from_wavenumber(k, DEPTH)), "amplitude": ka / k})
    return pd.DataFrame(rows).set_index("label")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="2 λ/D × 2 ka, 15 s")
    parser.add_argument("--out", default="floewarp-output/chain_pair", help="output folder (default: %(default)s)")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_pair.py {' '.join(sys.argv[1:])}".strip())
    grid = conditions(args.quick)
    duration = 15.0 if args.quick else 30.0
    chains = pd.DataFrame({"floe_count": FLOES, "boundary": "open", "diameter": DIAMETER, "depth": DEPTH,
                           "frequency": grid["frequency"], "amplitude": grid["amplitude"], "forcing": grid["forcing"],
                           "concentration": 1 / (1 + grid["gap_over_diameter"]), "edge_barrier": False,
                           "duration": duration, "average_start": duration / 3}, index=grid.index)
    result = floewarp.simulate_chains(chains, keep_floes=True, progress=False)
    summary = result.summary
    floes = result.floes
    rest_length = FLOES * DIAMETER * (1 + grid["gap_over_diameter"]) - grid["gap_over_diameter"] * DIAMETER
    table = grid.assign(
        status=summary["status"],
        collisions_per_floe_per_period=summary["collisions"] / (FLOES * duration) / summary["frequency"],
        rafting_events=summary["rafting_events"], contact_time_fraction=summary["contact_time_fraction"],
        spread=summary["length"] / rest_length - 1)
    by_floe = floes.pivot(index="chain", columns="index", values="drift_force")
    table["drift_force_up_wave"] = by_floe[0]
    table["drift_force_middle"] = by_floe[FLOES // 2]
    table["drift_force_down_wave"] = by_floe[FLOES - 1]
    out = Path(args.out)
    write_table(table, out, "chain_pair", "chain_pair_chains")
    pd.set_option("display.width", 200)
    for gap, group in table.groupby("gap_over_diameter"):
        print(f"\nrest gap s/D {gap:g}: collisions per floe per period (rafting events) / chain spread")
        for forcing in ("potential", "pair"):
            own = group[group["forcing"] == forcing]
            cells = own.apply(lambda r: f"{r['collisions_per_floe_per_period']:.2f} ({r['rafting_events']}) / "
                                        f"{r['spread']:+.2f}", axis=1)
            shown = pd.DataFrame({"wavelength_over_diameter": own["wavelength_over_diameter"], "ka": own["ka"],
                                  "cell": cells}).pivot(index="wavelength_over_diameter", columns="ka", values="cell")
            print(f"{forcing}:\n{shown.to_string()}")
        pair = group[group["forcing"] == "pair"]
        print("pair forcing, the floes' own drift forces [mN] (up-wave end / middle / down-wave end):")
        shown = pair.assign(cell=pair.apply(lambda r: f"{1e3 * r['drift_force_up_wave']:.2f} / "
                                                      f"{1e3 * r['drift_force_middle']:.2f} / "
                                                      f"{1e3 * r['drift_force_down_wave']:.2f}", axis=1))
        print(shown.pivot(index="wavelength_over_diameter", columns="ka", values="cell").to_string())
    print(f"\nwrote {out / 'chain_pair.parquet'} and .csv")


if __name__ == "__main__":
    main()
