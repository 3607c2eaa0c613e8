"""Make the example basin campaign that ships with floewarp (floewarp/data/example_campaign/).

Three runs of the paper's set-up, simulated by floewarp with an envelope of their own, sampled at
the tracker's 200 Hz, and written in the real export formats (floewarp.measurement_files): a
Qualisys 6D TSV per run with the two bodies "Ice 2 V2" (wave side) and "Ice 3", 0.1 mm of tracker
noise, and a four-channel wave-probe file (0.2 mm of noise; the incident probe at disk 1, the
others down-wave).

The tracks are **body-local**, as real exports are: each rigid body was defined where its disk
rested, s0 = 20 mm from the other (the run sheet's s0), so both positions start near 0. Between
the definition and the record's start the disks drifted a little (``drift``, the change of their
gap, and disk 1 by ``DEFINITION_OFFSET``): the runs are simulated from a gap of s0 + drift, and
the bodies rest a few mm apart at the first frame. ``--centres`` writes the same runs as absolute
centres instead (the tracker's origin 1.2 m up-wave of disk 1), for the comparison of conventions.
The files are gzipped; ``floewarp.experiments.example_campaign(dir)`` writes them out.

    python studies/make_example_campaign.py            # rewrite floewarp/data/example_campaign/
    python studies/make_example_campaign.py --quick    # into floewarp-output/example_campaign, 20 s runs
    python studies/make_example_campaign.py --centres  # the same runs as absolute centres, floewarp-output/example_campaign_centres
"""

from __future__ import annotations

import argparse
import gzip
import sys
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp
from floewarp import measurement_files as files
from floewarp.experiments import envelope_model, simulated_tracks

ROOT = Path(__file__).resolve().parents[1]
RUNS = pd.DataFrame({
    "frequency": [1.0, 1.4, 0.75],
    "amplitude": [0.0172, 0.0086, 0.0344],
    "t_s": [2.5, 3.0, 1.8],
    "beta": [2.0, 1.6, 2.4],
    "phase": [0.3, 1.9, 4.4],
    "c_d": [0.005, 0.002, 0.016],
    "drift": [0.0024, 0.0016, -0.0021],
    "note": ["regime II expected (Fig. 10 condition)", "regime I expected", "regime II expected"],
}, index=["run01", "run02", "run03"])
PROBE_POSITIONS = {"Ch0_Incident WP": 0.0, "Ch1_Phase WP": 0.21, "Ch2_WP1": 1.5, "Ch3_WP2": 3.0}
TRACKER_ORIGIN = 1.2  # m: with --centres, disk 1 rests 1.2 m down-wave of the tracker's origin
DEFINITION_OFFSET = 0.0013  # m: disk 1's drift between its body's definition and the record's start
SHEET_S0 = 0.02  # m: the gap at the bodies' definition, the run sheet's s0
DIAMETER = 0.4
TRACKER_NOISE = 0.0001  # m: white noise on each body's x, about what a QTM rigid body of several markers shows


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="20 s runs into floewarp-output/example_campaign")
    parser.add_argument("--out", type=Path, help="folder (default: the package's data folder, or with --quick floewarp-output/...)")
    parser.add_argument("--centres", action="store_true", help="write the tracks as absolute centres instead of body-local")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/make_example_campaign.py {' '.join(sys.argv[1:])}".strip())
    if args.out is None and (args.quick or args.centres):
        out = ROOT / "floewarp-output" / ("example_campaign_centres" if args.centres else "example_campaign")
    else:
        out = args.out or ROOT / "floewarp" / "data" / "example_campaign"
    out.mkdir(parents=True, exist_ok=True)
    duration = 20.0 if args.quick else 60.0
    cases = RUNS.drop(columns=["note", "drift"]).assign(duration=duration, s0=SHEET_S0 + RUNS["drift"])
    result = floewarp.simulate(cases, trajectories=True, sample_rate=200.0)
    rng = np.random.default_rng(2017)
    sheet = []
    for label, run in RUNS.iterrows():
        tracks = simulated_tracks(result, label, noise=TRACKER_NOISE, seed=int(rng.integers(1 << 30)))
        t = tracks[tracks["body"] == "Disk1"]["time"].to_numpy()
        centre_1 = tracks[tracks["body"] == "Disk1"]["x"].to_numpy()
        centre_2 = tracks[tracks["body"] == "Disk2"]["x"].to_numpy()
        if args.centres:
            positions = {"Ice 2 V2": TRACKER_ORIGIN + centre_1, "Ice 3": TRACKER_ORIGIN + centre_2}
        else:  # each body's origin where its disk rested at the definition, SHEET_S0 apart
            positions = {"Ice 2 V2": centre_1 - DEFINITION_OFFSET,
                         "Ice 3": centre_2 - (DIAMETER + SHEET_S0 + DEFINITION_OFFSET)}
        files.write_qtm_tsv(out / f"{label}.tsv", t, positions)
        probe_t = np.arange(0.0, duration + 1e-9, 0.01)
        k = result.summary.loc[label, "wavenumber"]
        elevation = {}
        for channel, x in PROBE_POSITIONS.items():
            eta = envelope_model(probe_t, run["amplitude"], run["t_s"], run["beta"], run["phase"] + k * x, run["frequency"])
            elevation[channel] = eta + 0.0002 * rng.standard_normal(len(probe_t))
        zero = {c: 2.0 + 0.05 * i for i, c in enumerate(PROBE_POSITIONS)}
        gain = {c: 5.72 - 0.03 * i for i, c in enumerate(PROBE_POSITIONS)}
        files.write_probes(out / f"{label}_probes.txt", probe_t, elevation, zero=zero, gain=gain)
        n = int(result.summary.loc[label, "n_collisions"])
        sheet.append({"run": label, "tracks": f"{label}.tsv", "probes": f"{label}_probes.txt",
                      "frequency": run["frequency"], "amplitude": run["amplitude"], "s0": SHEET_S0,
                      "simulated_collisions": n, "note": run["note"]})
        print(f"{label}: f = {run['frequency']} Hz, a_m = {1000 * run['amplitude']:.1f} mm: {n} collisions in the simulation")
    pd.DataFrame(sheet).to_csv(out / "runsheet.csv", index=False)
    if not args.quick and args.out is None and not args.centres:
        for path in list(out.iterdir()):
            if path.suffix in (".tsv", ".txt"):
                path.with_name(path.name + ".gz").write_bytes(gzip.compress(path.read_bytes(), 9, mtime=0))
                path.unlink()
    size = sum(p.stat().st_size for p in out.iterdir())
    print(f"wrote {out}/ ({size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
