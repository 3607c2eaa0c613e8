"""The pair table's d/D and h/D axes (issue 28 §1): how well interpolation between its slices
does, and how far the d/D axis moves the lab's disks.

The table has slices of nodes, the lab disks' d/D 0.0225 and thick floes' d/D 0.06 on the lab's
h/D 2.08, and the lab disks on h/D 0.6; ``floewarp.pair_hydrodynamics`` interpolates the pair's
interaction (each disk's excitation over a lone disk's, each disk's drift less a lone disk's)
linearly in d/D and, between the depths, linearly in tanh kh. This study

1. sets every node solved between two slices (a folder of ``studies/pair_table_nodes/``: d/D
   0.04 on h/D 2.08, ``python studies/pair_table.py --draft 0.04 --gap 0.05 --kd 4.8 4.2 2.3`` and
   ``--gap 0.4 --kd 4.8 5.4``; the lab disks on h/D 1.25, the barrier-free campaign's water,
   ``--depth 1.25``; thick floes on h/D 0.6, the slice the table fills) beside the interpolation
   at its d/D and h/D: each disk's |surge excitation ratio| and drift change, the largest
   difference of any excitation ratio and of the drift changes, and the bracketing slices' own
   difference along the axis the node lies between (what carrying the nearest slice over would
   miss);
2. gives, for the lab's disks (d/D 0.024: 1.2 kg, 0.4 m, on fresh water), the largest change of
   the interaction over the table's nodes between the interpolation and the thin slice alone
   (what the d/D axis changed for the paper's cases).

    python studies/pair_draft_axis.py                                   # the d/D 0.04 nodes
    python studies/pair_draft_axis.py --nodes studies/pair_table_nodes/d0.0225_h1.25
    python studies/pair_draft_axis.py --quick     # the same (nothing here takes long)
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

import floewarp
from floewarp.hydrodynamics import disk_draft
from floewarp.pair_hydrodynamics import shipped_pair_table

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pair_table  # noqa: E402  (the node layout and readers)


def interpolation_check(folder: Path, table=None) -> pd.DataFrame:
    """Each node of ``folder`` (one draft and depth between the table's slices, or of a slice
    ``table`` fills: ``PairTable.refilled``) against ``table`` (default: the shipped one)
    interpolated to its d/D and h/D: one row per node. The slices' difference is taken along d/D
    where the node's draft is none of the table's, else along h/D."""
    table = table or shipped_pair_table()
    rows = []
    for path in sorted(folder.glob("*.nc")):
        node = pair_table.parts_to_complex(xr.open_dataset(path)).isel(kD=0, gap_over_diameter=0)
        kd, gap = float(node.kD), float(node.gap_over_diameter)
        draft, depth = float(node.attrs["draft_over_diameter"]), float(node.attrs["depth_over_diameter"])
        solved = pair_table.interaction(node)
        values, inside = table.interpolate(kd, gap, draft, depth)
        if np.isclose(table.draft, draft).any():
            low, _ = table.interpolate(kd, gap, draft, table.depth[0])
            high, _ = table.interpolate(kd, gap, draft, table.depth[-1])
        else:
            low, _ = table.interpolate(kd, gap, table.draft[0], depth)
            high, _ = table.interpolate(kd, gap, table.draft[-1], depth)
        if not inside:
            continue
        ratio, drift = values["excitation_ratio"], values["drift_change"]
        rows.append({
            "d/D": draft, "h/D": depth, "kD": kd, "s/D": gap,
            "front F1/lone solved": abs(solved["excitation_ratio"][1, 0]), "interpolated": abs(ratio[1, 0]),
            "back F1/lone solved": abs(solved["excitation_ratio"][0, 0]), "interpolated ": abs(ratio[0, 0]),
            "drift change back, front solved": tuple(np.round(solved["drift_change"], 4)),
            "interpolated  ": tuple(np.round(drift, 4)),
            "max |ratio error|": float(np.abs(solved["excitation_ratio"] - ratio).max()),
            "slices' max |ratio difference|": float(np.abs(high["excitation_ratio"] - low["excitation_ratio"]).max()),
            "max |drift error|": float(np.abs(solved["drift_change"] - drift).max()),
            "slices' max |drift difference|": float(np.abs(high["drift_change"] - low["drift_change"]).max()),
        })
    return pd.DataFrame(rows)


def lab_disks_shift() -> dict:
    """The lab disks' d/D and the largest change of their interaction over the table's solved
    nodes between the interpolation at that d/D and the thin slice alone."""
    defaults = floewarp.validate_cases(pd.DataFrame([{"frequency": 1.0}])).iloc[0]
    draft = float(disk_draft(defaults["mass"], defaults["diameter"], defaults["water_density"]) / defaults["diameter"])
    table = shipped_pair_table()
    kd, gap = np.meshgrid(table.kd, table.gap, indexing="ij")
    depth = defaults["depth"] / defaults["diameter"]
    at_lab, inside = table.interpolate(kd, gap, draft, depth)
    thin, _ = table.interpolate(kd, gap, table.draft[0], depth)
    return {"d/D": draft, "weight toward the thick slice": (draft - table.draft[0]) / (table.draft[-1] - table.draft[0]),
            "max |ratio change|": float(np.nanmax(np.abs(at_lab["excitation_ratio"] - thin["excitation_ratio"])[inside])),
            "max |drift change| [rho g a^2 D]": float(np.nanmax(np.abs(at_lab["drift_change"] - thin["drift_change"])[inside]))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="the same study (it takes seconds)")
    parser.add_argument("--nodes", type=Path, default=pair_table.node_folder(0.04),
                        help="the nodes of a draft or depth between the table's slices (default: %(default)s)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/pair_draft_axis.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    table = shipped_pair_table()
    print(f"pair table drafts d/D {table.draft.tolist()}, depths h/D {table.depth.tolist()}, "
          f"{table.solved_nodes()} nodes solved" + (f", slices filled (d/D, h/D): {list(table.filled)}" if table.filled else ""))
    check = interpolation_check(args.nodes)
    if check.empty:
        print(f"no nodes in {args.nodes} inside the table: solve some with studies/pair_table.py --draft/--depth")
    else:
        with pd.option_context("display.width", 250, "display.max_columns", 20):
            print(check.to_string(index=False, float_format="%.4f"))
    print("the lab disks:", {key: round(value, 5) for key, value in lab_disks_shift().items()})


if __name__ == "__main__":
    main()
