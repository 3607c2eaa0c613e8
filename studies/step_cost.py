"""What one accepted step of the two-disk kernel costs on a CPU, and what its phases add to it.

Issue 29 §1: the lean kernel (the paper's cases take it) runs on tiled paper cases (60 s each,
the default tolerances) in four ways that need no rebuild, because each phase has a run-time
switch: as ``simulate`` runs it; without the overwash clock (``overwash_interval`` 0); also
without the simulated 200 Hz tracker (``tracking_interval`` 0); also without the steady-window
integrals (the window starts at the record's end). The variants alternate round by round in one
process on one thread (one launch, Warp's CPU runs a launch's threads one after the other), and
each figure is the best of its rounds, in nanoseconds per step (accepted and rejected). The
differences are the phases' costs; what is left is the Dormand–Prince step, the contact search
and the loop. The machine is shared and noisy: only differences larger than the spread between
rounds mean anything.

    python studies/step_cost.py                     # 440 cases, 6 rounds
    python studies/step_cost.py --quick             # 88 cases, 3 rounds
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import warp as wp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))

from benchmark_cases import tiled_paper_cases  # noqa: E402

from floewarp.cases import validate_cases, wave_quantities  # noqa: E402
from floewarp.engine import integrator_settings, pack_for_kernel, potential_forcing  # noqa: E402
from floewarp.kernels import two_disk  # noqa: E402
from floewarp.options import SimulateOptions  # noqa: E402

EVENT_CAPACITY = 32


def variants(packed: dict, options: SimulateOptions) -> dict:
    """name -> (packed cases, integrator settings): each variant switches one more phase off."""
    settings = integrator_settings(options)
    untracked = integrator_settings(options)
    untracked.tracking_interval = 0.0
    no_clock = dict(packed, overwash_interval=np.zeros_like(packed["overwash_interval"]))
    no_window = dict(no_clock, steady_start=packed["duration"].copy())
    return {"as simulate runs it": (packed, settings), "no overwash clock": (no_clock, settings),
            "  and no tracker": (no_clock, untracked), "  and no steady window": (no_window, untracked)}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=440)
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--quick", action="store_true", help="88 cases, 3 rounds")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/step_cost.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    count, rounds = (88, 3) if args.quick else (args.cases, args.rounds)
    device = wp.get_device("cpu")
    options = SimulateOptions(event_capacity=EVENT_CAPACITY)
    complete = validate_cases(tiled_paper_cases(count))
    waves = wave_quantities(complete)
    packed, _steady_start = pack_for_kernel(complete, waves, potential_forcing(complete, waves), options)
    if two_disk.kernel_for(packed, slice(0, count)) is not two_disk.integrate_two_disk_lean:
        raise AssertionError("the tiled paper cases should take the lean kernel")
    slots = np.full(count, -1, dtype=np.int32)
    launches = {name: (two_disk.upload_cases(cases, slice(0, count), device), settings)
                for name, (cases, settings) in variants(packed, options).items()}
    best = dict.fromkeys(launches, np.inf)
    steps = {}
    for round_index in range(rounds + 1):  # round 0 builds or loads the module: not timed
        for name, ((cases, _keep), settings) in launches.items():
            out = two_disk.allocate_outputs(count, EVENT_CAPACITY, slots, 1, device)
            started = time.perf_counter()
            wp.launch(two_disk.integrate_two_disk_lean, dim=count, inputs=[cases, settings, out], device=device)
            wp.synchronize_device(device)
            if round_index:
                best[name] = min(best[name], time.perf_counter() - started)
            raw = two_disk.download_outputs(out, count, EVENT_CAPACITY, device)
            steps[name] = int(raw["steps_accepted"].sum() + raw["steps_rejected"].sum())
    print(f"{count} tiled paper cases (60 s), lean kernel, one thread, best of {rounds} rounds:")
    previous = None
    for name, seconds in best.items():
        per_step = seconds / steps[name] * 1e9
        change = "" if previous is None else f"  ({per_step - previous:+.0f} ns)"
        print(f"  {name:24s} {seconds:7.3f} s  {per_step:6.0f} ns per step  ({steps[name]} steps){change}")
        previous = per_step
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
