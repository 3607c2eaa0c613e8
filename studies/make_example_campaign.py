"""Make the example basin campaign that ships with floewarp (floewarp/data/example_campaign/).

Three runs of the paper's set-up, simulated by floewarp with an envelope of their own, sampled at
the tracker's 200 Hz, and written in the real export formats (floewarp.measurement_files): a
Qualisys 6D TSV per run with the two bodies "Ice 2 V2" (wave side) and "Ice 3", 0.3 mm of tracker
noise, positions in the basin frame (the tracker's origin 1.2 m up-wave of disk 1), and a
four-channel wave-probe file (0.2 mm of noise; the incident probe at disk 1, the others down-wave).
The files are gzipped; ``floewarp.experiments.example_campaign(dir)`` writes them out.

    python studies/make_example_campaign.py            # rewrite floewarp/data/example_campaign/
    python studies/make_example_campaign.py --quick    # into floewarp-output/example_campaign, 20 s runs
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
    "note": ["regime II expected (Fig. 10 condition)", "regime I expected", "regime II expected"],
}, index=["run01", "run02", "run03"])
PROBE_POSITIONS = {"Ch0_Incident WP": 0.0, "Ch1_Phase WP": 0.21, "Ch2_WP1": 1.5, "Ch3_WP2": 3.0}
TRACKER_ORIGIN = 1.2  # m: disk 1 rests 1.2 m down-wave of the tracker's origin


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="20 s runs into floewarp-output/example_campaign")
    parser.add_argument("--out", type=Path, help="folder (default: the package's data folder, or with --quick floewarp-output/...)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/make_example_campaign.py {' '.join(sys.argv[1:])}".strip())
    out = args.out or (ROOT / "floewarp-output" / "example_campaign" if args.quick else ROOT / "floewarp" / "data" / "example_campaign")
    out.mkdir(parents=True, exist_ok=True)
    duration = 20.0 if args.quick else 60.0
    cases = RUNS.drop(columns=["note"]).assign(duration=duration)
    result = floewarp.simulate(cases, trajectories=True, sample_rate=200.0)
    rng = np.random.default_rng(2017)
    sheet = []
    for label, run in RUNS.iterrows():
        tracks = simulated_tracks(result, label, noise=0.0003, seed=int(rng.integers(1 << 30)))
        t = tracks[tracks["body"] == "Disk1"]["time"].to_numpy()
        positions = {"Ice 2 V2": TRACKER_ORIGIN + tracks[tracks["body"] == "Disk1"]["x"].to_numpy(),
                     "Ice 3": TRACKER_ORIGIN + tracks[tracks["body"] == "Disk2"]["x"].to_numpy()}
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
        sheet.append({"run": label, "tracks": f"{label}.tsv", "probes": f"{label}_probes.txt",
                      "frequency": run["frequency"], "amplitude": run["amplitude"], "s0": 0.02, "note": run["note"]})
        n = int(result.summary.loc[label, "n_collisions"])
        print(f"{label}: f = {run['frequency']} Hz, a_m = {1000 * run['amplitude']:.1f} mm: {n} collisions in the simulation")
    pd.DataFrame(sheet).to_csv(out / "runsheet.csv", index=False)
    if not args.quick and args.out is None:
        for path in list(out.iterdir()):
            if path.suffix in (".tsv", ".txt"):
                path.with_name(path.name + ".gz").write_bytes(gzip.compress(path.read_bytes(), 9, mtime=0))
                path.unlink()
    size = sum(p.stat().st_size for p in out.iterdir())
    print(f"wrote {out}/ ({size / 1e6:.2f} MB)")


if __name__ == "__main__":
    main()
