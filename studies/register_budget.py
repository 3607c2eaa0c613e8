"""The two-disk kernel under register budgets and block sizes: is the profile's limiter removable?

Nsight Compute puts ``integrate_two_disk`` at 255 registers per thread on an H100, 12.5 %
theoretical occupancy (register-limited) and about 3.5 × 10⁹ bytes of local-memory spills:
latency-bound, with the SMs 25 % busy. This study compiles the same kernel function again under
``cuda_max_registers`` caps (``__maxnreg__``: more warps resident, more spills),
optionally with spills to shared memory (``enable_cuda_smem_spilling``), and launches it with
several block sizes, on the same packed paper cases. For each variant it prints the kernel time
(CUDA events, best of ``--repeats``), cases/s, and whether every output array is bit-identical
with the uncapped build of its kind, whole or lean (a register cap changes the schedule, not the
arithmetic; the lean and the whole builds differ by rounding, so each is its own reference).

    python studies/register_budget.py --device cuda                 # 2^18 paper cases of 60 s
    python studies/register_budget.py --device cuda --cases 1000000
    python studies/register_budget.py --quick                       # CPU: the variants build and agree
    python studies/register_budget.py --device cuda --precision float32 --only lean "lean, max 128 registers"

On the CPU the caps do not apply (they are CUDA attributes): there the study only checks that
the variants run and agree.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # benchmark, also under PYTHONSAFEPATH

import warp as wp  # noqa: E402

from benchmark_cases import DEFAULTS, tiled_paper_cases  # noqa: E402
from floewarp.cases import validate_cases, wave_quantities  # noqa: E402
from floewarp.device import resolve_device  # noqa: E402
from floewarp.engine import integrator_settings, kernel_module, pack_for_kernel, potential_forcing  # noqa: E402
from floewarp.kernels.build_options import MODULE_OPTIONS  # noqa: E402
from floewarp.options import SimulateOptions  # noqa: E402

VARIANTS = (
    ("default", {}, 256),
    ("block 128", {}, 128),
    ("block 64", {}, 64),
    ("max 168 registers", {"cuda_max_registers": 168}, 256),
    ("max 128 registers", {"cuda_max_registers": 128}, 256),
    ("max 128 + smem spills", {"cuda_max_registers": 128, "enable_cuda_smem_spilling": True}, 256),
    ("max 96 registers", {"cuda_max_registers": 96}, 256),
    ("max 64 registers", {"cuda_max_registers": 64}, 256),
    # The lean build (slope forcing, barriers, no overwash damping: the paper's cases take it).
    ("lean", {"lean": True}, 256),
    ("lean, max 168 registers", {"lean": True, "cuda_max_registers": 168}, 256),
    ("lean, max 128 registers", {"lean": True, "cuda_max_registers": 128}, 256),
    ("lean, max 96 registers", {"lean": True, "cuda_max_registers": 96}, 256),
)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--cases", type=int, default=1 << 18)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="200 cases, one repeat, three variants")
    parser.add_argument("--only", nargs="*", help="names of the variants to run (the default build always runs first)")
    parser.add_argument("--precision", default="float64", choices=("float64", "float32"),
                        help="the build to vary (float32 at SimulateOptions.float32()'s tolerances)")
    parser.add_argument("--out", default="floewarp-output/register_budget.json")
    args = parser.parse_args(argv)
    simulate_options = (SimulateOptions.float32() if args.precision == "float32" else DEFAULTS).replace(event_capacity=32)
    kernels = kernel_module(args.precision)
    print(f"reproduce: python studies/register_budget.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    count, repeats, variants = ((200, 1, VARIANTS[:1] + VARIANTS[3:5] + VARIANTS[8:9]) if args.quick
                                else (args.cases, args.repeats, VARIANTS))
    if args.only:
        unknown = set(args.only) - {name for name, _, _ in VARIANTS}
        if unknown:
            parser.error(f"unknown variants {sorted(unknown)}; choose from {[name for name, _, _ in VARIANTS]}")
        variants = VARIANTS[:1] + tuple(v for v in VARIANTS[1:] if v[0] in args.only)
    device = resolve_device(args.device)
    complete = validate_cases(tiled_paper_cases(count))
    waves = wave_quantities(complete)
    # As simulate() packs them (the same steady window and step cap as the defaults).
    packed, _steady_start = pack_for_kernel(complete, waves, potential_forcing(complete, waves), simulate_options)
    event_capacity = simulate_options.event_capacity
    # simulate()'s defaults (SimulateOptions, or its float32 ones), with a smaller event log.
    settings = integrator_settings(simulate_options)
    cases, keep = kernels.upload_cases(packed, slice(0, count), device)
    slots = np.full(count, -1, dtype=np.int32)
    references, rows = {}, []
    for name, options, block in variants:
        build_options = {key: value for key, value in options.items() if key != "lean"}
        whole_or_lean = kernels.integrate_two_disk_lean if options.get("lean") else kernels.integrate_two_disk
        # A capped build is a module of its own, with the package's module options beside the cap.
        kernel = whole_or_lean if not build_options else wp.kernel(whole_or_lean.func, module="unique",
                                                                   module_options=MODULE_OPTIONS, **build_options)
        out = kernels.allocate_outputs(count, event_capacity, slots, 1, device)
        started = time.perf_counter()
        wp.launch(kernel, dim=min(count, 64), inputs=[cases, settings, out], device=device, block_dim=block)  # build, load
        wp.synchronize_device(device)
        build = time.perf_counter() - started
        best = None
        for _ in range(repeats):
            begin, end = wp.Event(device, enable_timing=True) if device.is_cuda else None, None
            started = time.perf_counter()
            if device.is_cuda:
                end = wp.Event(device, enable_timing=True)
                wp.record_event(begin)
            wp.launch(kernel, dim=count, inputs=[cases, settings, out], device=device, block_dim=block)
            if device.is_cuda:
                wp.record_event(end)
            wp.synchronize_device(device)
            seconds = wp.get_event_elapsed_time(begin, end) / 1000.0 if device.is_cuda else time.perf_counter() - started
            best = seconds if best is None else min(best, seconds)
        raw = kernels.download_outputs(out, count, event_capacity, device)
        # Each build against the uncapped one of its own kind (whole or lean): a register cap or a
        # block size moves no bit, but the lean and the whole builds contract multiply-adds
        # differently (kernels/build_options.py; NVRTC does too), so they agree only to rounding.
        kind = bool(options.get("lean"))
        if not build_options:
            references.setdefault(kind, raw)
        reference = references.get(kind)
        same = None if reference is None else all(np.array_equal(raw[key], reference[key], equal_nan=True)
                                                  for key in reference if key != "trajectory")
        rows.append(dict(variant=name, block_dim=block, **options, kernel_seconds=best, cases_per_second=count / best,
                         build_seconds=build, bit_identical=same,
                         collisions=int(raw["collision_count"].sum()), steps=int(raw["steps_accepted"].sum())))
        print(f"{name:24s} block {block:4d}: kernel {best:8.3f} s  {count / best:10.4g} cases/s  "
              f"bit-identical {same}  (build {build:.0f} s)", flush=True)
    base = rows[0]["kernel_seconds"]
    for row in rows:
        row["speedup"] = base / row["kernel_seconds"]
    record = dict(device=str(device), name=wp.get_device(device).name, cases=count, precision=args.precision,
                  variants=rows)
    out_path = Path(args.out)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(record, indent=1))
    print(f"wrote {out_path}")


if __name__ == "__main__":
    main()
