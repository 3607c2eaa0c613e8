"""Collision, rafting and overwash maps of the lab disks without edge barriers.

The seed paper's disks carried edge barriers "to prevent rafting" (Sec. II A). Here the same
disks (D = 0.4 m, T = 15 mm, 1.2 kg, the lab moorings) go without them, over a/s0 × λ/D at two
initial separations s0, under the three forcings (the pair's where its table reaches, λ/D ≥ 1.05), and the maps are set beside what the seed paper
cites of Bennetts & Williams (2015): 80 thin disks without barriers, λ from about 2/3 D to 6 D
and ka ≈ 0.04–0.26; "collisions were most forceful in the mid-wavelength regime and … for tests
in this regime with large incident steepnesses, the collisions turn into rafting events"
(Yiew et al. 2017, Sec. I). The mid-wavelength regime is not quantified there; this study takes
the middle third (in log λ) of their range, λ/D ≈ 1.3–2.9, and says so.

For each separation and forcing it prints, and writes to --out (Parquet + CSV):
- where the pairs raft (n_rafting > 0) and are overwashed, by λ/D band and steepness ka;
- the share of contact events that are rafting, at small (ka < 0.1) and large (ka ≥ 0.15)
  steepness in each band: B&W's second statement is that it grows with ka mid-wavelength;
- the mean V_col of the collisions by band at ka within B&W's range: their first statement is
  that it peaks mid-wavelength.

    python studies/rafting_map.py                      # 24 λ/D × 12 a × 2 s0 × 3 forcings, ~3 min on 2 cores
    python studies/rafting_map.py --quick              # 8 × 5, one forcing (slope), ~10 s
    python studies/rafting_map.py --figures docs/figures
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import BoundaryNorm, ListedColormap
from matplotlib.figure import Figure

import floewarp
from floewarp.figures import plain_log_labels, save_figure
from floewarp.pair_hydrodynamics import shipped_pair_table
from floewarp.tables import write_table

SEPARATIONS = (0.02, 0.1)
#: Bennetts & Williams (2015) as the seed paper cites them: λ/D range and ka range of their tests.
BW_WAVELENGTH_OVER_D = (2 / 3, 6.0)
BW_STEEPNESS = (0.04, 0.26)
#: Log-thirds of B&W's λ/D range: short, mid (their "mid-wavelength regime"), long; and beyond it.
BANDS = {"short": (2 / 3, 1.31), "mid": (1.31, 2.88), "long": (2.88, 6.0), "beyond": (6.0, np.inf)}


def run(quick: bool, device: str) -> pd.DataFrame:
    """The summary of every case: λ/D × amplitude × s0 × forcing, disks without barriers."""
    wavelengths = np.geomspace(0.8, 12.0, 8 if quick else 24)
    amplitudes = np.linspace(0.005, 0.06, 5 if quick else 12)
    forcings = ("slope",) if quick else ("slope", "potential", "pair")
    frames = []
    for forcing in forcings:
        # The pair table ends at kD 6 (λ/D 1.05): the pair forcing runs the wavelengths inside it.
        kept = wavelengths[wavelengths >= 2 * np.pi / shipped_pair_table().kd[-1]] if forcing == "pair" else wavelengths
        for s0 in SEPARATIONS:
            cases = floewarp.grid(amplitude=amplitudes, wavelength_over_D=kept, s0=s0, edge_barrier=False,
                                  forcing=forcing)
            cases.index = [f"{forcing}_s{s0:g}_{i}" for i in range(len(cases))]
            frames.append(floewarp.simulate(cases, device, progress=False).summary)
    summary = pd.concat(frames)
    summary["band"] = pd.cut(summary["wavelength_over_D"], [b[0] for b in BANDS.values()] + [np.inf],
                             labels=list(BANDS), right=False).astype(object).fillna("below")
    summary["rafting_share"] = np.where(summary["n_collisions"] > 0,
                                        summary["n_rafting"] / summary["n_collisions"].clip(lower=1), np.nan)
    return summary


def statements(summary: pd.DataFrame) -> pd.DataFrame:
    """Per forcing, separation and λ/D band: cases, the share that rafted and that were overwashed,
    the rafting share of contacts at ka < 0.1 and ka ≥ 0.15, and the mean V_col of the collisions
    inside B&W's steepness range (unbroken waves only)."""
    rows = []
    ok = summary[(summary["status"] == "ok") & ~summary["breaking"]]
    for (forcing, s0, band), group in ok.groupby(["forcing", "s0", "band"], sort=False):
        gentle = group[group["steepness"] < 0.1]
        steep = group[group["steepness"] >= 0.15]
        in_range = group[group["steepness"].between(*BW_STEEPNESS)]
        rows.append({
            "forcing": forcing, "s0": s0, "band": band, "cases": len(group),
            "p_rafted": group["rafted"].mean(), "p_overwash": group["overwash"].mean(),
            "rafting_share_gentle": gentle["rafting_share"].mean(), "rafting_share_steep": steep["rafting_share"].mean(),
            "v_col_mean_bw": in_range["v_col_mean"].mean(),
            "ka_first_raft": group.loc[group["rafted"], "steepness"].min(),
        })
    return pd.DataFrame(rows)


def figure(summary: pd.DataFrame, forcing: str, folders) -> list[Path]:
    """Rows: the two separations; columns: the paper's regime with rafting marked, the share of
    contacts that raft, and the overwash fraction; B&W's test range outlined, breaking hatched."""
    chosen = summary[summary["forcing"] == forcing]
    fig = Figure(figsize=(15, 8.4))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(SEPARATIONS), 3, sharex=True)
    regime_colours = ListedColormap(["0.85", "mediumpurple", "tab:green"])
    for row, s0 in enumerate(SEPARATIONS):
        cases = chosen[chosen["s0"] == s0]
        grid = {name: cases.pivot(index="amplitude", columns="wavelength_over_D", values=name)
                for name in ("regime_code", "rafting_share", "overwash_fraction", "steepness", "breaking_code")}
        x = grid["steepness"].columns.to_numpy()
        y = grid["steepness"].index.to_numpy() / s0
        panels = (("regime_code", regime_colours, BoundaryNorm([-0.5, 0.5, 1.5, 2.5], 3), "regime (I grey, III purple, II green)"),
                  ("rafting_share", "Oranges", None, "share of contact events that raft"),
                  ("overwash_fraction", "Blues", None, "overwash fraction of the steady window"))
        for col, (name, cmap, norm, title) in enumerate(panels):
            ax = axes[row, col]
            values = grid[name].to_numpy(dtype=float)
            options = dict(norm=norm) if norm is not None else dict(vmin=0, vmax=1)
            mesh = ax.pcolormesh(x, y, values, cmap=cmap, shading="nearest", **options)
            if col > 0:
                fig.colorbar(mesh, ax=ax)
            if name == "regime_code":
                rafted = cases.pivot(index="amplitude", columns="wavelength_over_D", values="n_rafting").to_numpy() > 0
                rows_, cols_ = np.nonzero(rafted)
                ax.scatter(x[cols_], y[rows_], marker="^", s=12, color="tab:orange", label="rafted", zorder=4)
            steep = grid["steepness"].to_numpy(dtype=float)
            for level, style in zip(BW_STEEPNESS, ("--", "-")):
                ax.contour(x, y, steep, levels=[level], colors="k", linestyles=style, linewidths=0.9)
            breaking = grid["breaking_code"].to_numpy(dtype=float) > 0.5
            rows_, cols_ = np.nonzero(breaking)
            ax.scatter(x[cols_], y[rows_], marker="x", s=10, color="0.4", zorder=4,
                       label="breaking (Miche)" if col == 0 else None)
            for edge in BW_WAVELENGTH_OVER_D:
                ax.axvline(edge, color="tab:red", lw=0.9, ls=":")
            ax.set_xscale("log")
            plain_log_labels(ax.xaxis)
            ax.set_title(f"s0 = {s0 * 1000:g} mm: {title}", fontsize=9)
            if row == len(SEPARATIONS) - 1:
                ax.set_xlabel("λ / D")
            if col == 0:
                ax.set_ylabel("a / s0")
    axes[0, 0].plot([], [], "k--", lw=0.9, label=f"ka = {BW_STEEPNESS[0]}")
    axes[0, 0].plot([], [], "k-", lw=0.9, label=f"ka = {BW_STEEPNESS[1]}")
    axes[0, 0].plot([], [], color="tab:red", ls=":", lw=0.9, label="B&W (2015) λ/D range")
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=5, fontsize=8, frameon=False)
    fig.suptitle(f"Lab disks without edge barriers, forcing = {forcing!r}: collisions, rafting and overwash")
    fig.tight_layout(rect=(0, 0.04, 1, 0.97))
    paths = []
    for folder in folders:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"rafting_map_{forcing}.png"
        save_figure(fig, path, dpi=110, study=__file__)
        paths.append(path)
    return paths


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="8 λ/D × 5 amplitudes, the slope forcing only")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--out", type=Path, default=Path("floewarp-output/rafting_map"))
    parser.add_argument("--figures", type=Path, help="also write the figures into this folder (e.g. docs/figures)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/rafting_map.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    summary = run(args.quick, args.device)
    summary["regime_code"] = summary["regime"].map({"I": 0, "III": 1, "II": 2})
    summary["breaking_code"] = summary["breaking"].astype(float)
    table = statements(summary)
    write_table(summary.drop(columns=["regime_code", "breaking_code"]), args.out, "cases", "rafting_map_cases")
    write_table(table, args.out, "bands", "rafting_map_bands", index=False)
    pd.set_option("display.width", 200)
    print(f"{len(summary)} cases, {int((summary['status'] != 'ok').sum())} not ok; "
          f"rafted {summary['rafted'].mean():.1%}, overwashed {summary['overwash'].mean():.1%} (all cases)")
    print(table.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
    folders = [args.out] + ([args.figures] if args.figures else [])
    for forcing in summary["forcing"].unique():
        for path in figure(summary, forcing, folders):
            print(f"wrote {path}")


if __name__ == "__main__":
    main()
