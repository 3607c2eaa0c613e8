"""Bit identity across revisions: capture the tables of representative runs, compare two captures.

A change that should not move results (a restructuring, a new process off by default) is checked
by capturing with the code before it and after it, then comparing column by column, bit for bit:

    git stash && python studies/bit_identity.py capture floewarp-output/before && git stash pop
    python studies/bit_identity.py capture floewarp-output/after
    python studies/bit_identity.py compare floewarp-output/before floewarp-output/after
    python studies/bit_identity.py capture DIR --quick          # the two-disk scenarios only (~5 s)

The scenarios: the paper's 22 conditions (with traces), RK4, the extended model, a small grid with
a short event log, the potential and pair forcings (with barriers and without), the calibrated paper cases, a small sweep, lab chains (periodic, open, moored,
soft), pair-forced chains (regular and JONSWAP), JONSWAP chains, the coupled attenuation (regular and JONSWAP) and the toolkit on the
shipped example campaign. Each is pickled as a dict of DataFrames; the comparison names every
column that differs and its largest relative difference, and columns that appear or vanish.
"""

from __future__ import annotations

import argparse
import json
import pickle
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp
from floewarp import experiments
from floewarp.validation import compare_with_paper


def _frames(result) -> dict:
    return {name: getattr(result, name) for name in ("summary", "events", "trajectories", "floes", "profile", "alpha",
                                                     "chains", "history") if hasattr(result, name)}


def paper():
    return _frames(floewarp.simulate(floewarp.paper_cases(), trajectories=["a20_f1", "a40_f0.5"]))


def paper_rk4():
    return _frames(floewarp.simulate(floewarp.paper_cases().iloc[:6], method="rk4", dt=2e-3))


def extended():
    return _frames(floewarp.simulate(floewarp.extended_cases(), trajectories=True))


def grid():
    cases = floewarp.grid(a_over_s0=np.linspace(0.25, 3, 6), wavelength_over_D=np.geomspace(1.5, 15, 6))
    return _frames(floewarp.simulate(cases, event_capacity=4))


def potential():
    """The potential forcing on the paper's cases, with barriers and without (rafting, overwash)."""
    cases = floewarp.paper_cases().assign(forcing="potential", M_d="auto", edge_barrier=True, overwash_damping=0.0)
    free = cases.assign(edge_barrier=False, overwash_damping=0.3).rename(index=lambda label: f"free_{label}")
    return _frames(floewarp.simulate(pd.concat([cases, free]), trajectories=["a20_f1"]))


def pair():
    """The pair forcing on the paper's cases, following each pair's mean gap, with barriers and without."""
    cases = floewarp.paper_cases().assign(forcing="pair", edge_barrier=True, overwash_damping=0.0)
    free = cases.assign(edge_barrier=False, overwash_damping=0.3).rename(index=lambda label: f"free_{label}")
    return _frames(floewarp.simulate(pd.concat([cases, free]), trajectories=["a20_f1"]))


def calibrated():
    cases = floewarp.calibrated_paper_cases()
    return {"cases": cases, **_frames(floewarp.simulate(cases))}


def validation():
    return {"table": compare_with_paper(floewarp.simulate(floewarp.paper_cases()).summary)}


def sweep():
    out = tempfile.mkdtemp()
    config = floewarp.SweepConfig(axes={"a_over_s0": {"start": 0.5, "stop": 2, "num": 3},
                                        "wavelength_over_D": {"start": 2, "stop": 8, "num": 3, "spacing": "log"}},
                                  replicates=2, out=out, chunk_cells=4, figures=False)
    result = floewarp.run_sweep(config, progress=False, log=lambda *_: None)
    return {"cells": result["cells"], "cases": floewarp.read_cases(out).sort_index()}


def chains():
    lab = pd.DataFrame(dict(floe_count=[32, 32, 32, 9, 12], frequency=[0.75, 1.0, 1.3, 1.0, 0.8], amplitude=0.02,
                            concentration=0.9, restitution=0.8, boundary=["periodic", "open", "moored", "periodic", "open"],
                            contact=["hard", "hard", "hard", "soft", "hard"], duration=10.0), index=list("abcde"))
    field = pd.DataFrame(dict(floe_count=[40, 40], sea="jonswap", hs=0.5, tp=6.0, diameter=2.0, thickness=0.3,
                              ice_density=917.0, depth=50.0, boundary=["open", "periodic"], concentration=0.8,
                              restitution=0.5, duration=20.0), index=["j1", "j2"])
    # The pair forcing along open chains (each floe among its neighbours, through the pair table).
    pair = pd.DataFrame(dict(floe_count=6, boundary="open", frequency=[1.3, 1.0], amplitude=[0.02, 0.01], t_s=2.0,
                             c_d=0.05, concentration=[0.95, 0.8], forcing="pair", duration=10.0), index=["p1", "p2"])
    # And in a JONSWAP sea, each component's interaction at its own kD.
    pair_jonswap = pd.DataFrame(dict(floe_count=6, boundary="open", sea="jonswap", hs=0.03, tp=0.9, t_s=2.0, c_d=0.05,
                                     concentration=0.9, forcing="pair", duration=6.0), index=["pj"])
    return {"lab": _frames(floewarp.simulate_chains(lab, event_capacity=16, keep_floes=True)),
            "jonswap": _frames(floewarp.simulate_chains(field, dt=0.01, keep_floes=True)),
            "pair": _frames(floewarp.simulate_chains(pair, event_capacity=16, keep_floes=True)),
            "pair_jonswap": _frames(floewarp.simulate_chains(pair_jonswap, event_capacity=16, keep_floes=True))}


def attenuation():
    row = dict(boundary="open", floe_count=30, diameter=2.0, thickness=0.5, ice_density=917.0, concentration=0.8,
               restitution=0.5, c_d=0.01, depth=200.0, t_s=0.0, seed=0)
    options = dict(periods=10, average_periods=5, floes_per_bin=5, replicates=2, max_iterations=3)
    regular = pd.DataFrame([dict(row, sea="regular", frequency=0.125, amplitude=0.5)], index=["regular"])
    jonswap = pd.DataFrame([dict(row, sea="jonswap", hs=1.0, tp=8.0, components=6)], index=["jonswap"])
    return {"regular": _frames(floewarp.attenuate(regular, **options)),
            "jonswap": _frames(floewarp.attenuate(jonswap, **options))}


def toolkit():
    folder = Path(tempfile.mkdtemp())
    sheet = experiments.example_campaign(folder)
    return {"runs": experiments.analyze_runs(pd.read_csv(sheet), folder)}


SCENARIOS = {f.__name__: f for f in (paper, paper_rk4, extended, grid, potential, pair, calibrated, validation, sweep, chains, attenuation,
                                     toolkit)}
QUICK = ("paper", "paper_rk4", "extended", "grid", "potential", "pair")


def capture(out: Path, names) -> None:
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            tables = SCENARIOS[name]()
        with open(out / f"{name}.pkl", "wb") as handle:
            pickle.dump(tables, handle)
        print(f"captured {name}", flush=True)


#: The frozen bits the suite holds the model to (tests/test_rafting.py): what ``freeze`` writes.
FROZEN = Path(__file__).resolve().parents[1] / "tests" / "data"
PAPER_BIT_COLUMNS = ("n_collisions", "f_col", "v_col_mean", "v_col_max", "t_first", "separation_mean", "midpoint_drift",
                     "relative_surge", "min_gap", "surge_amplitude_1", "surge_amplitude_2", "v_col_tracked_mean",
                     "steps_accepted", "steps_rejected")
CHAIN_BIT_COLUMNS = ("collisions", "contact_events", "impacts", "v_col_mean", "dissipated_energy", "energy_residual",
                     "max_overlap", "contact_time_fraction", "wave_power_rate")


def _hex(values) -> list[str]:
    return [float(v).hex() for v in np.asarray(values, dtype=float)]


def freeze(commit: str) -> None:
    """Write tests/data/paper_bits.json (paper_cases() with default options) and chain_bits.json
    (the barrier chains listed in that file) from the code as it is: for a change meant to move
    those results, said so in its commit. ``commit``: the revision the bits are of."""
    result = floewarp.simulate(floewarp.paper_cases())
    paper = {"note": f"bits of paper_cases() with default options at {commit}: float.hex of each value; regenerate "
                     "(python studies/bit_identity.py freeze COMMIT) only for a change meant to move these numbers",
             "labels": [str(label) for label in result.summary.index],
             "summary": {c: _hex(result.summary[c]) for c in PAPER_BIT_COLUMNS},
             "events": {c: _hex(result.events[c]) for c in ("t", "v1", "v2")}}
    (FROZEN / "paper_bits.json").write_text(json.dumps(paper, indent=0))
    chain_file = FROZEN / "chain_bits.json"
    chains = pd.DataFrame(json.loads(chain_file.read_text())["chains"])
    chains = chains.set_index("label")
    summary = floewarp.simulate_chains(chains, dt=1e-3).summary
    frozen = {"note": f"bits of these barrier chains (dt = 1e-3 s) at {commit}: float.hex of each value; regenerate "
                      "(python studies/bit_identity.py freeze COMMIT) only for a change meant to move these numbers",
              "chains": chains.reset_index().to_dict(orient="list"),
              "summary": {c: _hex(summary[c]) for c in CHAIN_BIT_COLUMNS}}
    chain_file.write_text(json.dumps(frozen, indent=0))
    print(f"froze {FROZEN / 'paper_bits.json'} and {chain_file} at {commit}")


def _differences(before, after, where: str) -> list[str]:
    if isinstance(before, dict):
        found = []
        for key in before:
            found += [f"{where}/{key}: gone"] if key not in after else _differences(before[key], after[key], f"{where}/{key}")
        return found + [f"{where}/{key}: new" for key in after if key not in before]
    if not isinstance(before, pd.DataFrame):
        return [] if np.array_equal(np.asarray(before), np.asarray(after)) else [f"{where}: differs"]
    found = []
    gone, new = set(before.columns) - set(after.columns), set(after.columns) - set(before.columns)
    if gone or new:
        found.append(f"{where}: columns gone {sorted(gone)}, new {sorted(new)}")
    if not before.index.equals(after.index):
        return found + [f"{where}: the rows differ"]
    for column in [c for c in before.columns if c in after.columns]:
        a, b = before[column].to_numpy(), after[column].to_numpy()
        try:
            a, b = a.astype(float), b.astype(float)
        except (TypeError, ValueError):
            if not all(x == y or (pd.isna(x) and pd.isna(y)) for x, y in zip(a, b)):
                found.append(f"{where}[{column}]: differs")
            continue
        if not np.array_equal(a, b, equal_nan=True):
            with np.errstate(invalid="ignore", divide="ignore"):
                relative = np.nanmax(np.abs(a - b) / np.maximum(np.abs(a), 1e-300))
            found.append(f"{where}[{column}]: differs, largest relative difference {relative:.3g}")
    return found


def compare(before: Path, after: Path) -> int:
    differing = 0
    for path in sorted(before.glob("*.pkl")):
        other = after / path.name
        if not other.exists():
            print(f"{path.stem}: not captured in {after}")
            continue
        with open(path, "rb") as a, open(other, "rb") as b:
            found = _differences(pickle.load(a), pickle.load(b), path.stem)
        print(f"{path.stem}: {'bit-identical' if not found else 'DIFFERS'}")
        for line in found:
            print(f"    {line}")
        differing += bool(found)
    return 1 if differing else 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    take = commands.add_parser("capture", help="run the scenarios and pickle their tables into DIR")
    take.add_argument("out", type=Path)
    take.add_argument("--quick", action="store_true", help="the two-disk scenarios only")
    take.add_argument("--only", nargs="*", choices=sorted(SCENARIOS), help="these scenarios only")
    frozen = commands.add_parser("freeze", help="rewrite the bits the suite is held to (tests/data/*_bits.json)")
    frozen.add_argument("commit", help="the revision the bits are of (for the files' notes)")
    against = commands.add_parser("compare", help="compare two captures, column by column")
    against.add_argument("before", type=Path)
    against.add_argument("after", type=Path)
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/bit_identity.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    if args.command == "freeze":
        freeze(args.commit)
        return 0
    if args.command == "compare":
        return compare(args.before, args.after)
    capture(args.out, args.only or (QUICK if args.quick else tuple(SCENARIOS)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
