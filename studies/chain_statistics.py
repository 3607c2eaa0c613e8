"""Lab-scale chains of the paper's disks over the Table I conditions, beside the two-disk results.

For each of the 22 conditions: the two-disk engine (moored pair), the same pair as a 2-floe
moored chain (a check: they agree), and a periodic chain of free-floating lab disks with the
paper's initial gap s0 = 20 mm. Writes a table and a figure of collision rate and V_col.

    python studies/chain_statistics.py [--floes 16] [--quick] [--out DIR]
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import matplotlib

matplotlib.use("Agg")  # a script: its figures go to files
import matplotlib.pyplot as plt  # noqa: E402

import floewarp  # noqa: E402

LAB_DENSITY = 1.2 / (np.pi * 0.2**2 * 0.015)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--floes", type=int, default=16, help="least floes per periodic chain (default: %(default)s)")
    parser.add_argument("--quick", action="store_true", help="20 s records instead of 60 s")
    parser.add_argument("--out", default="floewarp-output/chain_statistics")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_statistics.py {' '.join(sys.argv[1:])}".strip())
    duration = 20.0 if args.quick else 60.0
    cases = floewarp.paper_cases().assign(duration=duration)
    disks = floewarp.simulate(cases).summary
    common = dict(frequency=cases["frequency"], amplitude=cases["amplitude"], c_d=cases["c_d"], ice_density=LAB_DENSITY,
                  concentration=0.4 / 0.42, duration=duration)
    pair = floewarp.simulate_chains(pd.DataFrame({**common, "floe_count": 2, "boundary": "moored"}, index=cases.index)).summary
    # A periodic line holds a whole number of wavelengths: take, per condition, the smallest floe
    # count >= --floes whose line (0.42 m per disk) is within 3 % of a whole number of wavelengths.
    counts = []
    for wavelength in cases["paper_wavelength"]:
        n = args.floes
        while abs(n * 0.42 / wavelength - round(n * 0.42 / wavelength)) * wavelength > 0.03 * wavelength or n * 0.42 < wavelength:
            n += 1
        counts.append(n)
    chain = floewarp.simulate_chains(pd.DataFrame({**common, "floe_count": counts, "boundary": "periodic"},
                                                  index=cases.index)).summary
    table = pd.DataFrame({
        "frequency": cases["frequency"], "a_over_s0": cases["paper_a_over_s0"], "paper_regime": cases["paper_regime"],
        "two_disk_collisions": disks["n_collisions"], "two_disk_rate_per_disk": disks["n_collisions"] / (2 * duration),
        "two_disk_v_col": disks["v_col_mean"], "pair_chain_collisions": pair["collisions"],
        "chain_floes": chain["floe_count"], "chain_wavelength": chain["peak_wavelength"],
        "chain_rate_per_floe": chain["collision_rate_per_floe"], "chain_v_col": chain["v_col_mean"],
        "chain_dissipation_rate": chain["dissipation_rate"], "chain_gap_cv": chain["gap_cv"], "chain_status": chain["status"],
    })
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "chain_statistics.csv")
    table.to_parquet(out / "chain_statistics.parquet")
    print(table.to_string(float_format="%.4g"))
    print("the 2-floe moored chain matches the two-disk engine on",
          int((table["pair_chain_collisions"] == table["two_disk_collisions"]).sum()), "of 22 collision counts")

    fig, axes = plt.subplots(1, 2, figsize=(11, 4))
    for amplitude, marker in zip((0.5, 1.0, 2.0), ("o", "s", "^")):
        rows = table[np.isclose(table["a_over_s0"], amplitude)]
        axes[0].plot(rows["frequency"], rows["two_disk_rate_per_disk"], marker + "--", label=f"two disks, a/s0 = {amplitude:g}")
        axes[0].plot(rows["frequency"], rows["chain_rate_per_floe"], marker + "-", label=f"chain of {args.floes}, a/s0 = {amplitude:g}")
        axes[1].plot(rows["frequency"], 1000 * rows["two_disk_v_col"], marker + "--")
        axes[1].plot(rows["frequency"], 1000 * rows["chain_v_col"], marker + "-")
    axes[0].set_yscale("symlog", linthresh=0.01)
    axes[0].set_ylabel("collisions per floe per second")
    axes[1].set_ylabel("mean V_col [mm/s]")
    for ax in axes:
        ax.set_xlabel("f [Hz]")
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    fig.savefig(out / "chain_statistics.png", dpi=120)
    print(f"wrote {out}/chain_statistics.csv, .parquet, .png")


if __name__ == "__main__":
    main()
