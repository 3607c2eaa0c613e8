"""The lean two-disk kernel alone, timed on tiled paper cases: one process, a few launches.

For comparing source trees side by side on one device (``studies/device_tree_ab.sh`` runs it under
each tree's installed ``floewarp`` in turn): the cases are packed once, uploaded once, and the
lean kernel (``two_disk.integrate_two_disk_lean``, the build the paper's cases take) is launched
``--launches`` times after one untimed launch that builds or loads the module; each launch's kernel
time [s] is printed, then the best. Only the kernel is timed: no tables.

    python studies/lean_kernel_time.py --device cuda --cases 262144 --launches 3
    python studies/lean_kernel_time.py --quick        # 64 cases on the CPU
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import warp as wp

sys.path.insert(0, str(Path(__file__).resolve().parent))  # benchmark_cases, also under PYTHONSAFEPATH
from benchmark_cases import tiled_paper_cases  # noqa: E402

from floewarp.cases import validate_cases, wave_quantities  # noqa: E402
from floewarp.engine import integrator_settings, pack_for_kernel, potential_forcing  # noqa: E402
from floewarp.kernels import two_disk  # noqa: E402
from floewarp.options import SimulateOptions  # noqa: E402

EVENT_CAPACITY = 32


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--cases", type=int, default=262144)
    parser.add_argument("--launches", type=int, default=3)
    parser.add_argument("--quick", action="store_true", help="64 cases on the CPU, one launch")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/lean_kernel_time.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    device_name, count, launches = ("cpu", 64, 1) if args.quick else (args.device, args.cases, args.launches)
    device = wp.get_device(device_name)
    options = SimulateOptions(event_capacity=EVENT_CAPACITY)
    complete = validate_cases(tiled_paper_cases(count))
    waves = wave_quantities(complete)
    packed, _steady_start = pack_for_kernel(complete, waves, potential_forcing(complete, waves), options)
    rows = slice(0, count)
    if two_disk.kernel_for(packed, rows) is not two_disk.integrate_two_disk_lean:
        raise AssertionError("the tiled paper cases should take the lean kernel")
    settings = integrator_settings(options)
    cases, _keep = two_disk.upload_cases(packed, rows, device)
    slots = np.full(count, -1, dtype=np.int32)
    best = np.inf
    for launch in range(launches + 1):  # launch 0 builds or loads the module: not timed
        out = two_disk.allocate_outputs(count, EVENT_CAPACITY, slots, 1, device)
        wp.synchronize_device(device)
        started = time.perf_counter()
        wp.launch(two_disk.integrate_two_disk_lean, dim=count, inputs=[cases, settings, out], device=device)
        wp.synchronize_device(device)
        seconds = time.perf_counter() - started
        raw = two_disk.download_outputs(out, count, EVENT_CAPACITY, device)
        steps = int(raw["steps_accepted"].sum() + raw["steps_rejected"].sum())
        if launch:
            best = min(best, seconds)
            print(f"launch {launch}: {seconds:.4f} s, {steps} steps, {raw['collision_count'].sum()} collisions", flush=True)
    print(f"best: {best:.4f} s for {count} cases on {device_name} ({count / best:.4g} cases/s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
