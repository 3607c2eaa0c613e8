"""Field scale: pancake-ice chains under JONSWAP seas.

Floes D = 0.3–3 m (thickness 0.1 D, at most 0.1 m, density 917 kg/m³), concentrations
50–100 %, seas Hs = 0.5–4 m, Tp = 6–16 s on 100 m of water; restitution 0.5. Tabulates and
plots collision rate, V_col, dissipation and the attenuation it implies (α = ε_d / 2F)
against Hs, Tp and floe size.

    python studies/field_scale.py [--quick] [--device cuda] [--out DIR]
"""

import argparse
import itertools
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="fewer cases, 60 s records, 16 components")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--floes", type=int, default=64)
    parser.add_argument("--out", default="floewarp-output/field_scale")
    args = parser.parse_args()
    print(f"reproduce: python studies/field_scale.py {' '.join(sys.argv[1:])}".strip())
    if args.quick:
        hs, tp, diameters, concentrations, duration, components = (0.5, 2.0, 4.0), (6.0, 10.0), (0.3, 3.0), (0.8,), 60.0, 16
    else:
        hs, tp, diameters, concentrations, duration, components = (0.5, 1.0, 2.0, 4.0), (6.0, 10.0, 16.0), (0.3, 1.0, 3.0), (0.5, 0.8, 1.0), 300.0, 32
    rows = list(itertools.product(hs, tp, diameters, concentrations))
    chains = pd.DataFrame(rows, columns=["hs", "tp", "diameter", "concentration"])
    chains = chains.assign(sea="jonswap", gamma=3.3, components=components, depth=100.0, ice_density=917.0,
                           thickness=np.minimum(0.1 * chains["diameter"], 0.1), floe_count=args.floes,
                           boundary="periodic", restitution=0.5, c_d=0.01, t_s=20.0, duration=duration,
                           diameter_spread=0.2)
    chains.loc[chains["concentration"] >= 1.0, "concentration"] = 0.999
    chains.index = [f"hs{r.hs:g}_tp{r.tp:g}_d{r.diameter:g}_c{r.concentration:g}" for r in chains.itertuples()]
    result = floewarp.simulate_chains(chains, device=args.device, dt=0.01, contact_rounds=4)
    table = result.summary
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    table.to_csv(out / "field_scale.csv")
    table.to_parquet(out / "field_scale.parquet")
    columns = ["hs", "tp", "diameter", "concentration", "collision_rate_per_floe", "v_col_mean", "dissipation_rate",
               "attenuation_rate", "status"]
    print(table[columns].to_string(float_format="%.3g"))
    print(f"{result.timings['floe_steps'] / result.timings['kernel']:.3g} floe-steps/s")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(3, 4, figsize=(15, 9))
    for row, (axis, label) in enumerate((("hs", "Hs [m]"), ("tp", "Tp [s]"), ("diameter", "D [m]"))):
        grouped = table.groupby(axis)
        for col, (name, ylabel) in enumerate((("collision_rate_per_floe", "collisions / floe / s"),
                                              ("v_col_mean", "mean V_col [m/s]"),
                                              ("dissipation_rate", "dissipation [W/m²]"),
                                              ("attenuation_rate", "implied α [1/m]"))):
            ax = axes[row, col]
            ax.plot(grouped[name].median().index, grouped[name].median().values, "o-", label="median")
            ax.fill_between(grouped[name].median().index, grouped[name].quantile(0.25), grouped[name].quantile(0.75),
                            alpha=0.3, label="interquartile")
            ax.set_xlabel(label)
            ax.set_ylabel(ylabel)
            if name in ("dissipation_rate", "attenuation_rate"):
                ax.set_yscale("log")
    axes[0, 0].legend(fontsize=7)
    fig.suptitle("Pancake-ice chains under JONSWAP seas (medians over the other inputs)")
    fig.tight_layout()
    fig.savefig(out / "field_scale.png", dpi=120)
    print(f"wrote {out}/field_scale.csv, .parquet, .png")


if __name__ == "__main__":
    main()
