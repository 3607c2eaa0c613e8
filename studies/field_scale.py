"""Field scale: chains of floes under JONSWAP seas, with the attenuation they cause computed.

An open chain of floes (the incident sea entering at its up-wave end) for every combination of
significant wave height Hs, peak period Tp, mean floe diameter D, concentration and restitution,
on deep water (500 m): pancakes of 0.3 m to floes of 30 m, thickness 0.05 + 0.1 D m (at most 1 m),
density 917 kg/m³, drag c_d = 0.01. For each, ``floewarp.attenuate`` solves the coupled wave
energy balance (the local amplitude of every component follows from the energy the floes take),
and records the impact statistics, the dissipation split into collisions, drag and moorings, the
transmission, α(f) per component and its power law α ∝ f^n.

Writes a gridded dataset as NetCDF through xarray (dims hs, tp, diameter, concentration,
restitution, and f_over_fp for α; CF units and long names), the tables as Parquet and CSV, and
figures; prints the headline numbers and the wall time.

The floes carry no edge barriers (field floes have none): a contact whose edges pass one above
the other rafts (``floewarp.kernels.rafting``), and water over a floe's edge is overwash; the
tables report rafting events, rafted time and overwashed floes per sea state. ``--edge-barrier``
runs the floes with barriers instead (no rafting: the study before rafting existed).

Caveats: 1D (one row of floes in a strip one diameter wide, a unidirectional sea), no wave
scattering or reflection by the floes, no floe breakup, no ridging; rafting stops where one floe
lies wholly on another (``raft_stops``); floes are rigid and slide on the wave slope (the paper's
Eq. 5), so they do not flex, and overwash water does not change their motion.

    python studies/field_scale.py --quick                 # 12 cases, about a minute
    python studies/field_scale.py                         # 216 cases (Hs 0.5-6 m, Tp 6-16 s, D 0.3-30 m, ...)
    python studies/field_scale.py --device cuda --fsd power
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from pathlib import Path

import matplotlib
import numpy as np
import pandas as pd
import xarray as xr

matplotlib.use("Agg")  # a script: its figures go to files
import matplotlib.pyplot as plt  # noqa: E402

import floewarp  # noqa: E402
from floewarp import alpha_resolved  # noqa: E402
from floewarp.attenuation import attenuate, floe_layout  # noqa: E402
from floewarp.chains import CHAIN_COLUMNS, CHAIN_SUMMARY_COLUMNS  # noqa: E402
from floewarp.figures import legend_outside, plain_log_labels, save_figure  # noqa: E402
from floewarp.schema import ATTENUATION_ALPHA_COLUMNS, ATTENUATION_SUMMARY_COLUMNS, describe  # noqa: E402
from floewarp.tables import write_table  # noqa: E402

FULL = dict(hs=(0.5, 2.0, 4.0, 6.0), tp=(6.0, 10.0, 16.0), diameter=(0.3, 3.0, 30.0), concentration=(0.5, 0.8, 1.0),
            restitution=(0.3, 0.9))
QUICK = dict(hs=(0.5, 2.0, 4.0), tp=(6.0, 10.0), diameter=(0.3, 3.0), concentration=(0.8,), restitution=(0.5,))
AXES = ("hs", "tp", "diameter", "concentration", "restitution")
AXIS_UNITS = {"hs": ("m", "significant wave height"), "tp": ("s", "peak period"), "diameter": ("m", "mean floe diameter"),
              "concentration": ("1", "fraction of the line covered by floes"), "restitution": ("1", "restitution coefficient"),
              "f_over_fp": ("1", "component frequency over the peak frequency")}
STATISTICS = ("impacts_per_floe_per_period", "impact_rate_per_floe", "collision_rate_per_floe", "v_col_mean",
              "contact_time_fraction", "transmission", "incident_flux", "dissipation", "dissipation_collisions",
              "dissipation_drag", "dissipation_moorings", "energy_closure", "alpha_peak", "alpha_peak_stderr", "alpha_exponent",
              "alpha_prefactor", "length", "iterations", "rafting_events", "raft_time_fraction", "overwashed_floes",
              "overwash_fraction")


def field_chains(grid: dict, floes: int, components: int, edge_barrier: bool = False) -> pd.DataFrame:
    rows = list(itertools.product(*(grid[a] for a in AXES)))
    chains = pd.DataFrame(rows, columns=list(AXES))
    chains = chains.assign(sea="jonswap", gamma=3.3, components=components, depth=500.0, ice_density=917.0,
                           thickness=np.minimum(0.05 + 0.1 * chains["diameter"], 1.0), floe_count=floes, boundary="open",
                           c_d=0.01, t_s=0.0, diameter_spread=0.3, edge_barrier=edge_barrier)
    chains.index = [f"hs{r.hs:g}_tp{r.tp:g}_d{r.diameter:g}_c{r.concentration:g}_e{r.restitution:g}" for r in chains.itertuples()]
    return chains


def dataset(summary: pd.DataFrame, alpha: pd.DataFrame, grid: dict):
    """The study as an xarray Dataset on its grid, with CF units and long names."""
    coords = {a: (a, np.asarray(grid[a], float), {"units": AXIS_UNITS[a][0], "long_name": AXIS_UNITS[a][1]}) for a in AXES}
    index = pd.MultiIndex.from_product([grid[a] for a in AXES], names=list(AXES))
    shape = tuple(len(grid[a]) for a in AXES)
    variables = {}
    for name in STATISTICS:
        values = summary.set_index(list(AXES))[name].astype(float).reindex(index).to_numpy().reshape(shape)
        unit, meaning = describe(name, ATTENUATION_SUMMARY_COLUMNS, CHAIN_SUMMARY_COLUMNS)
        variables[name] = (AXES, values, {"units": "1" if unit in ("-", "") else unit.replace("^", ""), "long_name": meaning})
    merged = alpha.merge(summary[list(AXES)], left_on="chain", right_index=True)
    peak = 1.0 / merged["tp"]
    merged["f_over_fp"] = np.round(merged["frequency"] / peak, 6)
    ratios = np.sort(merged["f_over_fp"].unique())
    coords["f_over_fp"] = ("f_over_fp", ratios, {"units": "1", "long_name": AXIS_UNITS["f_over_fp"][1]})
    full = pd.MultiIndex.from_product([grid[a] for a in AXES] + [ratios], names=list(AXES) + ["f_over_fp"])
    cube = merged.set_index(list(AXES) + ["f_over_fp"])["alpha"].reindex(full).to_numpy().reshape(shape + (len(ratios),))
    variables["alpha"] = (AXES + ("f_over_fp",), cube, {"units": "1/m", "long_name": "attenuation coefficient of each sea component"})
    out = xr.Dataset(variables, coords=coords)
    out.attrs.update(title="floewarp field-scale study: impacts and wave attenuation computed from chains of floes",
                     Conventions="CF-1.8", source=f"floewarp {floewarp.__version__}",
                     caveats="1D chains, unidirectional sea, no scattering, no floe breakup, no ridging; rafting stops where one floe lies wholly on another")
    return out


def resolved(summary: pd.DataFrame) -> pd.Series:
    """Cases whose α at the spectral peak is positive and more than two standard errors above 0."""
    return pd.Series(alpha_resolved(summary["alpha_peak"], summary["alpha_peak_stderr"]), index=summary.index)


def figures(summary: pd.DataFrame, alpha: pd.DataFrame, out: Path) -> list:
    # Only the cases whose solve converged and whose energy closed (status ok); an α at the peak
    # within two standard errors of zero is not resolved (the floes' scatter hides it): not drawn.
    summary = summary[summary["status"] == "ok"].copy()
    summary.loc[~resolved(summary), "alpha_peak"] = np.nan
    alpha = alpha[alpha["chain"].isin(summary.index)]
    fig, axes = plt.subplots(2, 3, figsize=(16, 8.5))
    panels = (("impacts_per_floe_per_period", "impacts per floe per peak period", False),
              ("alpha_peak", "α at the spectral peak [1/m]", True),
              ("transmission", "transmitted / incident flux", False))
    for col, (name, label, log) in enumerate(panels):
        for row, axis in enumerate(("hs", "diameter")):
            ax = axes[row, col]
            other = "diameter" if axis == "hs" else "hs"
            for value, group in summary.groupby(other):
                median = group.groupby(axis)[name].median()
                ax.plot(median.index, median.values, "o-", label=f"{other} = {value:g}")
            ax.set_xlabel({"hs": "Hs [m]", "diameter": "mean floe diameter D [m]"}[axis])
            ax.set_ylabel(label)
            ax.set_title(f"{label}: median over the other inputs", fontsize=9)
            if axis == "diameter":
                ax.set_xscale("log")
                plain_log_labels(ax.xaxis)
            if log:
                ax.set_yscale("log")
                ax.set_ylim(bottom=1e-9)  # α below this is no attenuation at field scale (1/1000 km)
            legend_outside(ax)
    fig.suptitle(f"Field-scale chains of floes under JONSWAP seas, {len(summary)} cases of status ok "
                 "(1D, no scattering, breakup or ridging)")
    fig.tight_layout()
    paths = [out / "field_scale.png"]
    save_figure(fig, paths[0], dpi=110, study=__file__)
    plt.close(fig)

    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.8))
    merged = alpha.merge(summary[["tp", "hs"]], left_on="chain", right_index=True)
    merged["f_over_fp"] = merged["frequency"] * merged["tp"]
    # The components the power law is fitted to: energetic (over 1 % of the peak's energy) and
    # resolved (α more than two standard errors above zero).
    peak_amplitude = merged.groupby("chain")["amplitude_in"].transform("max")
    merged = merged[(merged["amplitude_in"] ** 2 > 0.01 * peak_amplitude**2)
                    & alpha_resolved(merged["alpha"], merged["alpha_stderr"])]
    for tp, group in merged.groupby("tp"):
        curve = group.groupby(np.round(group["f_over_fp"], 3))["alpha"].median()
        left.loglog(curve.index, curve.values, "o-", label=f"Tp = {tp:g} s")
    left.set_xlabel("f / f_p")
    left.set_ylabel("α [1/m] (median over Hs, D, concentration, ε)")
    left.set_title("attenuation per component (energetic, resolved)", fontsize=10)
    legend_outside(left)
    exponents = summary["alpha_exponent"].dropna()
    right.hist(exponents, bins=20, color="tab:blue", alpha=0.7)
    right.axvspan(2, 4, color="gold", alpha=0.3, label="field studies of the MIZ: n = 2-4", zorder=0)
    right.set_xlabel("fitted exponent n of α ∝ f^n")
    right.set_ylabel("cases")
    right.set_title(f"power-law exponents: median {exponents.median():.2f}", fontsize=10)
    legend_outside(right)
    fig.tight_layout()
    paths.append(out / "field_alpha.png")
    save_figure(fig, paths[1], dpi=110, study=__file__)
    plt.close(fig)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="12 cases, 32 floes, 12 periods")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--floes", type=int, help="floes per chain (default 32; quick 24)")
    parser.add_argument("--replicates", type=int, default=2, help="replicate chains per case")
    parser.add_argument("--components", type=int, default=16, help="JONSWAP components")
    parser.add_argument("--fsd", choices=["uniform", "power"], default="uniform",
                        help="floe-size distribution: uniform D (1 ± 0.3), or a power law N(>D) ~ D^-2 over D/3..3D")
    parser.add_argument("--edge-barrier", action="store_true",
                        help="floes with edge barriers (no rafting, overwash only over the barrier)")
    parser.add_argument("--out", default="floewarp-output/field_scale")
    parser.add_argument("--replot", action="store_true", help="redraw the figures from the tables in --out, without running")
    args = parser.parse_args(argv)
    if args.replot:
        out = Path(args.out)
        paths = figures(pd.read_parquet(out / "field_scale.parquet"), pd.read_parquet(out / "field_alpha.parquet"), out)
        print("wrote:\n" + "\n".join(f"  {path}" for path in paths))
        return
    print(f"reproduce: python studies/field_scale.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip(), flush=True)
    started = time.perf_counter()
    grid = QUICK if args.quick else FULL
    floes = args.floes or (24 if args.quick else 32)
    periods, average = (12.0, 8.0) if args.quick else (16.0, 10.0)
    chains = field_chains(grid, floes, args.components, args.edge_barrier)
    summaries, alphas, floe_steps, solve_seconds = [], [], 0, 0.0
    for tp, group in chains.groupby("tp"):
        layout = floe_layout(group, args.replicates, args.fsd, spread=0.3)
        result = attenuate(group, layout, args.device, dt=tp / 600.0, periods=periods, average_periods=average,
                           floes_per_bin=2, replicates=args.replicates, max_iterations=16,
                           progress=lambda line: print(f"  Tp = {tp:g} s: {line}", flush=True))
        summaries.append(result.summary)
        alphas.append(result.alpha)
        floe_steps += result.timings["floe_steps"]
        solve_seconds += result.timings["seconds"]
    summary = pd.concat(summaries).loc[chains.index]
    alpha = pd.concat(alphas, ignore_index=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    paths = write_table(summary, out, "field_scale", "field_scale", (ATTENUATION_SUMMARY_COLUMNS, CHAIN_SUMMARY_COLUMNS, CHAIN_COLUMNS))
    paths += write_table(alpha, out, "field_alpha", "attenuation_alpha", (ATTENUATION_ALPHA_COLUMNS,), index=False)
    data = dataset(summary, alpha, grid)
    data.to_netcdf(out / "field_scale.nc", engine="h5netcdf")
    paths.append(out / "field_scale.nc")
    paths += figures(summary, alpha, out)
    seconds = time.perf_counter() - started
    columns = ["hs", "tp", "diameter", "concentration", "restitution", "impacts_per_floe_per_period", "transmission",
               "alpha_peak", "alpha_exponent", "energy_closure", "rafting_events", "raft_time_fraction", "overwash_fraction",
               "status"]
    print(summary[columns].to_string(float_format="%.3g"))
    trusted = summary[summary["status"] == "ok"]
    print(f"(headline numbers over the {len(trusted)} cases of status ok: converged and energy closed)")
    exponents = trusted["alpha_exponent"].dropna()
    split = trusted[["dissipation_collisions", "dissipation_drag", "dissipation_moorings"]].sum()
    print(f"\n{len(summary)} cases in {seconds:.0f} s on {args.device}; statuses: {summary['status'].value_counts().to_dict()}")
    outside = summary["domain"] != ""
    print(f"outside their physics (floewarp.validity): {int(outside.sum())} of {len(summary)} cases "
          f"({summary.loc[outside, 'domain'].value_counts().to_dict()})")
    print(f"coupled solve: {floe_steps:.3g} floe-steps in {solve_seconds:.0f} s, {floe_steps / solve_seconds:.3g} floe-steps/s "
          "(every chain run, replicates included, host work included)")
    print(f"impacts per floe per peak period: median {trusted['impacts_per_floe_per_period'].median():.3g}, "
          f"largest {trusted['impacts_per_floe_per_period'].max():.3g}")
    if len(exponents):
        print(f"alpha ~ f^n: n median {exponents.median():.2f}, interquartile {exponents.quantile(0.25):.2f}-"
              f"{exponents.quantile(0.75):.2f} over {len(exponents)} cases (field studies: 2-4)")
    peak = trusted[resolved(trusted)]
    print(f"alpha at the spectral peak resolved (> 0 by more than two standard errors) in {len(peak)} of the "
          f"{len(trusted)} ok cases; median by diameter: "
          + ", ".join(f"D = {d:g} m: {g['alpha_peak'].median():.2g} 1/m ({len(g)})" for d, g in peak.groupby("diameter")))
    print(f"dissipation split over the ok cases: collisions {split.iloc[0] / split.sum():.1%}, drag {split.iloc[1] / split.sum():.1%}, "
          f"moorings {split.iloc[2] / split.sum():.1%}")
    # The closure relative to the flux drop is meaningless where the floes take almost nothing
    # (a drop of 1e-5 of the incident flux): the gap is also given as a fraction of the incident flux.
    drop = trusted["incident_flux"] - trusted["transmitted_flux"]
    gap = (drop - trusted["dissipation"] - trusted["floe_energy_gain"]).abs() / trusted["incident_flux"]
    taking = trusted[drop >= 1e-3 * trusted["incident_flux"]]
    print(f"energy books over the ok cases: |flux drop - dissipation - floe energy gain| median "
          f"{gap.median():.1e} of the incident flux (largest {gap.max():.1e}); "
          f"relative to the flux drop, median {taking['energy_closure'].median():+.1%} over the {len(taking)} cases whose "
          f"drop is at least 1e-3 of the incident flux (largest |closure| {taking['energy_closure'].abs().max():.1%})")
    print("wrote:")
    for path in paths:
        print(f"  {path}")


if __name__ == "__main__":
    main()
