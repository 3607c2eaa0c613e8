"""The example campaign's collisions under each detection method and gap convention.

The shipped campaign (floewarp/data/example_campaign) is written body-local, as real Qualisys
exports are; this study also writes the same tracks as absolute centres (each body's position
plus where it was defined), and analyses both files of every run with every method (authors,
paper, apex) and every ``--gap-from`` (auto, centres, body_local, first_frame), beside the
collisions of the simulations the runs were made from. A gap convention that does not fit a file
gives nonsense (a body-local file read as centres is one long contact); ``auto`` picks the one
that fits.

    python studies/tracker_conventions.py            # all three runs, 60 s each
    python studies/tracker_conventions.py --quick    # run01 only
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import pandas as pd

from floewarp import experiments as ex

ROOT = Path(__file__).resolve().parents[1]
# Where make_example_campaign.py defined the bodies: disk 1 at its rest position (1.3 mm up-wave of
# where the record starts), disk 2 D + s0 down-wave of it; with --centres the origin is 1.2 m up-wave.
DEFINITION = {"Ice 2 V2": 1.2 + 0.0013, "Ice 3": 1.2 + 0.0013 + 0.4 + 0.02}


def write_centres(sheet: pd.DataFrame, folder: Path, out: Path) -> None:
    """The campaign's body-local tracks rewritten as absolute centres into ``out``, probes copied."""
    out.mkdir(parents=True, exist_ok=True)
    for name in sheet["tracks"]:
        tracks = ex.read_qtm_tsv(folder / name)
        wide = tracks.pivot(index="time", columns="body", values="x")
        ex.write_qtm_tsv(out / name, wide.index.to_numpy(),
                         {body: wide[body].to_numpy() + DEFINITION[body] for body in tracks.attrs["bodies"]})
    for name in sheet["probes"]:
        (out / name).write_bytes((folder / name).read_bytes())


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="run01 only")
    parser.add_argument("--out", type=Path, default=ROOT / "floewarp-output" / "tracker_conventions")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/tracker_conventions.py {' '.join(sys.argv[1:])}".strip())
    local = args.out / "body_local"
    sheet = pd.read_csv(ex.example_campaign(local))
    if args.quick:
        sheet = sheet.iloc[:1]
    write_centres(sheet, local, args.out / "centres")
    rows = []
    for written in ("body_local", "centres"):
        for method in ex.DetectionOptions.CHOICES["method"]:
            for gap_from in ex.DetectionOptions.CHOICES["gap_from"]:
                options = ex.DetectionOptions(method=method, gap_from=gap_from)
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", RuntimeWarning)  # polyfit on the nonsense conventions
                    table = ex.analyze_runs(sheet, args.out / written, options=options)
                for run, found, convention in zip(table["run"], table["n_collisions"], table["gap_convention"]):
                    rows.append({"file": written, "method": method, "gap_from": gap_from, "used": convention,
                                 "run": run, "n_collisions": found})
    counts = pd.DataFrame(rows).pivot_table(index=["file", "method", "gap_from", "used"], columns="run",
                                            values="n_collisions").astype(int)
    truth = sheet.set_index("run")["simulated_collisions"]
    exact = (counts == truth).sum(axis=1).rename("exact")
    counts = counts.join(exact).reset_index()
    print(f"simulated collisions: {truth.to_dict()}")
    print(counts.to_string(index=False))
    counts.to_csv(args.out / "counts.csv", index=False)
    print(f"wrote {args.out / 'counts.csv'}")


if __name__ == "__main__":
    main()
