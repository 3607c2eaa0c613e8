"""The two-disk kernel's builds timed against each other on the same packed cases, in one process.

``two_disk.kernel_for`` launches the lean build on slope-forced cases with barriers, the barrier
build on other cases with barriers, and the whole build on the rest; each gives the whole build's
bits on the cases it takes. This study launches the whole build and the build ``kernel_for`` picks
for tiled paper cases under one forcing, alternating, best of ``--rounds`` launches each on one CPU
thread (or one GPU), and checks that every output agrees within issue 29's agreement (the
tests' ``AGREEMENT`` of ``tests/test_kernel_boundary.py``: counts equal, event times within
1 ms, the rest within 0.5 %), printing the largest relative difference: the builds contract
multiply-adds differently, so they are not bit for bit the same (on the paper's own cases the
tests hold the slope forcing's builds to rounding; a tiled case can part by 1e-8). It compares the
raw outputs, not the tables: under the potential and pair forcings a few tiled cases, whose running
means carry the last bits' difference along, part by more than that in the raw sums (100 pair
cases on the CPU, 2026-12-22: 7 of them, by up to 0.56 of a surge moment, and 24 took a few
other steps), as the chaotic scenarios of
``studies/bit_identity.py`` do; the exit status is 1 only where the slope forcing's builds part. ``--only picked`` launches
the picked build alone (``studies/device_tree_ab.sh`` times source trees that way), with no check.
Each build's steps and collisions are printed beside its time, so that two trees' runs can be
seen to do the same work.

    python studies/build_timing.py --forcing pair --cases 300 --rounds 6
    python studies/build_timing.py --forcing potential
    python studies/build_timing.py --forcing slope --device cuda --cases 100000
    python studies/build_timing.py --forcing slope --device cuda --cases 262144 --rounds 3 --only picked
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import warp as wp

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from benchmark_cases import tiled_paper_cases  # noqa: E402
from test_kernel_boundary import AGREEMENT  # noqa: E402  (the tests' tolerance between builds)

from floewarp.cases import validate_cases, wave_quantities  # noqa: E402
from floewarp.device import resolve_device  # noqa: E402
from floewarp.engine import integrator_settings, pack_for_kernel, potential_forcing  # noqa: E402
from floewarp.kernels import two_disk  # noqa: E402
from floewarp.options import FORCINGS, SimulateOptions  # noqa: E402


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--forcing", choices=FORCINGS, default="pair")
    parser.add_argument("--cases", type=int, default=300)
    parser.add_argument("--rounds", type=int, default=6)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--only", choices=("whole", "picked"), help="launch one build alone (no bit check)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/build_timing.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    device = resolve_device(args.device)
    complete = validate_cases(tiled_paper_cases(args.cases).assign(forcing=args.forcing))
    waves = wave_quantities(complete)
    options = SimulateOptions(event_capacity=32)
    packed, _steady_start = pack_for_kernel(complete, waves, potential_forcing(complete, waves), options)
    cases, _keep = two_disk.upload_cases(packed, slice(0, args.cases), device)
    settings = integrator_settings(options)
    slots = np.full(args.cases, -1, dtype=np.int32)
    builds = {"whole": two_disk.integrate_two_disk, "picked": two_disk.kernel_for(packed, slice(0, args.cases))}
    if args.only:
        builds = {args.only: builds[args.only]}
    best, outputs = {name: np.inf for name in builds}, {}
    for _round in range(args.rounds + 1):  # the first round builds and loads the module
        for name, kernel in builds.items():
            out = two_disk.allocate_outputs(args.cases, options.event_capacity, slots, 1, device)
            started = time.perf_counter()
            wp.launch(kernel, dim=args.cases, inputs=[cases, settings, out], device=device)
            wp.synchronize_device(device)
            if _round:
                best[name] = min(best[name], time.perf_counter() - started)
            outputs[name] = two_disk.download_outputs(out, args.cases, options.event_capacity, device)
    for name, raw in outputs.items():
        steps = int(raw["steps_accepted"].sum() + raw["steps_rejected"].sum())
        print(f"{name} ({builds[name].key}): best {best[name]:.4f} s of {args.rounds}, {steps} steps, "
              f"{int(raw['collision_count'].sum())} collisions")
    if args.only:
        return 0
    agree, worst = builds_agree(outputs["whole"], outputs["picked"], **AGREEMENT)
    picked = builds["picked"].key
    print(f"{args.forcing}, {args.cases} cases on {device}: whole {best['whole']:.3f} s, {picked} "
          f"{best['picked']:.3f} s (best of {args.rounds}): {best['picked'] / best['whole']:.3f} of the whole "
          f"build's time; outputs within issue 29's agreement: {agree}, largest relative difference {worst:.2g}")
    return 0 if agree or args.forcing != "slope" else 1


def builds_agree(whole: dict, picked: dict, rtol: float, atol: float, time_atol: float, steps: bool):
    """Whether two builds' raw outputs (``two_disk.download_outputs``) agree: integer outputs
    (counts, statuses, and the step counts where ``steps``) exactly, floats within rtol relative or
    atol absolute, event times within time_atol [s]; and the largest relative difference of a float
    output."""
    agree, worst = True, 0.0
    for key, expected in whole.items():
        got = picked[key]
        if key == "trajectory" or (key.startswith("steps_") and not steps):
            continue
        if got.shape != expected.shape:
            return False, np.inf
        if not np.issubdtype(expected.dtype, np.floating):
            agree &= bool(np.array_equal(got, expected))
            continue
        tolerance = dict(rtol=0.0, atol=time_atol) if key == "event_time" else dict(rtol=rtol, atol=atol)
        agree &= bool(np.allclose(got, expected, equal_nan=True, **tolerance))
        finite = np.isfinite(expected) & np.isfinite(got)
        if finite.any():
            scale = np.maximum(np.abs(expected[finite]), atol / rtol)  # relative above atol's scale
            worst = max(worst, float(np.max(np.abs(got[finite] - expected[finite]) / scale)))
    return agree, worst


if __name__ == "__main__":
    raise SystemExit(main())
