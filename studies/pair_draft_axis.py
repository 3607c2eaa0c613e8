"""The pair table's d/D axis (issue 28 §1): how well linear interpolation between its two drafts
does, and how far it moves the lab's disks.

The table has two slices of nodes, the lab disks' d/D 0.0225 and thick floes' d/D 0.06 (on the
lab's h/D 2.08), and ``floewarp.pair_hydrodynamics`` interpolates the pair's interaction (each
disk's excitation over a lone disk's, each disk's drift less a lone disk's) linearly in d/D
between them. This study

1. sets every node solved at a draft between the two (``studies/pair_table_nodes/d0.04_h2.08/``,
   ``python studies/pair_table.py --draft 0.04 --gap 0.05 --kd 4.8 4.2 2.3`` and ``--gap 0.4 --kd
   4.8 5.4``) beside the
   interpolation at its draft: each disk's |surge excitation ratio| and drift change, the largest
   difference of any excitation ratio and of the drift changes, and the slices' own difference
   (what carrying the nearest slice over would miss);
2. gives, for the lab's disks (d/D 0.024: 1.2 kg, 0.4 m, on fresh water), the largest change of
   the interaction over the table's nodes between the interpolation and the thin slice alone
   (what the axis changed for the paper's cases).

    python studies/pair_draft_axis.py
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


def interpolation_check(folder: Path) -> pd.DataFrame:
    """Each node of ``folder`` (one draft between the table's) against the table interpolated to
    its draft: one row per node."""
    table = shipped_pair_table()
    rows = []
    for path in sorted(folder.glob("*.nc")):
        node = pair_table.parts_to_complex(xr.open_dataset(path)).isel(kD=0, gap_over_diameter=0)
        kd, gap, draft = float(node.kD), float(node.gap_over_diameter), float(node.attrs["draft_over_diameter"])
        solved = pair_table.interaction(node)
        values, inside = table.interpolate(kd, gap, draft)
        thin, _ = table.interpolate(kd, gap, table.draft[0])
        thick, _ = table.interpolate(kd, gap, table.draft[-1])
        if not inside:
            continue
        ratio, drift = values["excitation_ratio"], values["drift_change"]
        rows.append({
            "d/D": draft, "kD": kd, "s/D": gap,
            "front F1/lone solved": abs(solved["excitation_ratio"][1, 0]), "interpolated": abs(ratio[1, 0]),
            "back F1/lone solved": abs(solved["excitation_ratio"][0, 0]), "interpolated ": abs(ratio[0, 0]),
            "drift change back, front solved": tuple(np.round(solved["drift_change"], 4)),
            "interpolated  ": tuple(np.round(drift, 4)),
            "max |ratio error|": float(np.abs(solved["excitation_ratio"] - ratio).max()),
            "slices' max |ratio difference|": float(np.abs(thick["excitation_ratio"] - thin["excitation_ratio"]).max()),
            "max |drift error|": float(np.abs(solved["drift_change"] - drift).max()),
            "slices' max |drift difference|": float(np.abs(thick["drift_change"] - thin["drift_change"]).max()),
        })
    return pd.DataFrame(rows)


def lab_disks_shift() -> dict:
    """The lab disks' d/D and the largest change of their interaction over the table's solved
    nodes between the interpolation at that d/D and the thin slice alone."""
    defaults = floewarp.validate_cases(pd.DataFrame([{"frequency": 1.0}])).iloc[0]
    draft = float(disk_draft(defaults["mass"], defaults["diameter"], defaults["water_density"]) / defaults["diameter"])
    table = shipped_pair_table()
    kd, gap = np.meshgrid(table.kd, table.gap, indexing="ij")
    at_lab, inside = table.interpolate(kd, gap, draft)
    thin, _ = table.interpolate(kd, gap, table.draft[0])
    return {"d/D": draft, "weight toward the thick slice": (draft - table.draft[0]) / (table.draft[-1] - table.draft[0]),
            "max |ratio change|": float(np.nanmax(np.abs(at_lab["excitation_ratio"] - thin["excitation_ratio"])[inside])),
            "max |drift change| [rho g a^2 D]": float(np.nanmax(np.abs(at_lab["drift_change"] - thin["drift_change"])[inside]))}


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="the same study (it takes seconds)")
    parser.add_argument("--nodes", type=Path, default=pair_table.node_folder(0.04),
                        help="the nodes of a draft between the table's (default: %(default)s)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/pair_draft_axis.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    table = shipped_pair_table()
    print(f"pair table drafts d/D {table.draft.tolist()}, {table.solved_nodes()} nodes solved")
    check = interpolation_check(args.nodes)
    if check.empty:
        print(f"no nodes in {args.nodes} inside the table: solve some with studies/pair_table.py --draft 0.04")
    else:
        with pd.option_context("display.width", 250, "display.max_columns", 20):
            print(check.to_string(index=False, float_format="%.4f"))
    print("the lab disks:", {key: round(value, 5) for key, value in lab_disks_shift().items()})


if __name__ == "__main__":
    main()
