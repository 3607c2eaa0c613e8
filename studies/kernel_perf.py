"""Where a CPU kernel's time goes, by function: perf samples of Warp's JIT-loaded code, named.

Warp 1.20 does not run CPU kernels from a shared object: it compiles each module to an object
file in its kernel cache and links it into the process with its own LLVM JIT (``wp_load_obj``),
so ``perf`` sees the kernel's samples as anonymous ``[JIT]`` addresses. This script runs the
two-disk kernel on the paper's cases under ``perf record`` and writes ``/tmp/perf-PID.map``
(perf's map of JIT code) from the object file's symbol table (``nm``) and the addresses the JIT
gave the exported ones (``wp_lookup``): each section of the object is placed whole, so a local
function's address is its section's base (from an exported symbol in it) plus its offset.
Functions the compiler inlined have no symbol of their own: their cost is their caller's.

    python studies/kernel_perf.py                      # 2000 paper cases (60 s), 1 thread, under perf
    python studies/kernel_perf.py --cases 4000 --forcing potential --top 30

Needs ``perf`` (Debian's linux-perf) and binutils' ``nm``; CPU only.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
from pathlib import Path

import warp as wp

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "studies"))
sys.path.insert(0, str(ROOT / "tests"))

import floewarp  # noqa: E402
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402
from floewarp.kernels import two_disk  # noqa: E402


def jit_symbols(module_exec, lookup) -> list[tuple[int, int, str]]:
    """(address, size, name) of every function in a loaded CPU module's object file: exported
    ones where the JIT put them, local ones at their offset from an exported one of their section."""
    listing = subprocess.run(["nm", "-S", "--defined-only", str(module_exec.binary_path)], capture_output=True,
                             text=True, check=True).stdout
    sections = subprocess.run(["objdump", "-t", str(module_exec.binary_path)], capture_output=True, text=True,
                              check=True).stdout
    section_of = {}
    for line in sections.splitlines():
        parts = line.split()
        if len(parts) >= 6 and parts[-1] and not line.startswith(("SYMBOL", "/")):
            section_of[parts[-1]] = parts[-3] if len(parts) >= 6 else ""
    functions = []
    for line in listing.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[2] in "tTwW":
            functions.append((int(parts[0], 16), int(parts[1], 16), parts[2], parts[3]))
    bases = {}
    for offset, _size, kind, name in functions:
        if kind in "TW":
            address = lookup(module_exec.handle.encode("utf-8"), name.encode("utf-8"))
            if address:
                bases.setdefault(section_of.get(name, ".text"), address - offset)
    out = []
    for offset, size, _kind, name in functions:
        base = bases.get(section_of.get(name, ".text"))
        if base is not None:
            out.append((base + offset, size, name))
    return out


def run(args) -> None:
    """The child: simulate the cases, then write the perf map of every loaded CPU module."""
    cases = tiled_paper_cases(args.cases)
    if args.forcing != "slope":
        cases = cases.assign(forcing=args.forcing)
    floewarp.simulate(cases.iloc[:8], threads=1, progress=False)  # build and load, outside the timing
    result = floewarp.simulate(cases, rtol=RTOL, atol=ATOL, max_step_periods=MAX_STEP_PERIODS, event_capacity=32,
                               threads=1, progress=False)
    print(f"kernel {result.timings['kernel']:.3f} s for {args.cases} cases", flush=True)
    lookup = wp._src.context.runtime.llvm.wp_lookup
    entries = []
    for module_exec in two_disk.integrate_two_disk.module.execs.values():
        if getattr(module_exec, "binary_path", None) and module_exec.device.is_cpu:
            entries += jit_symbols(module_exec, lookup)
    with open(f"/tmp/perf-{os.getpid()}.map", "w") as handle:
        for address, size, name in sorted(entries):
            handle.write(f"{address:x} {size:x} {name}\n")
    print(f"perf map: {len(entries)} functions of the kernel module", flush=True)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--forcing", default="slope", choices=("slope", "potential", "pair"))
    parser.add_argument("--top", type=int, default=25, help="functions shown")
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        run(args)
        return
    print(f"reproduce: python studies/kernel_perf.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    data = "/tmp/floewarp-kernel.perf"
    command = [sys.executable, __file__, "--child", "--cases", str(args.cases), "--forcing", args.forcing]
    subprocess.run(["perf", "record", "-F", "1999", "-o", data, "--"] + command, check=True)
    report = subprocess.run(["perf", "report", "-i", data, "--no-children", "--sort", "dso,symbol", "--stdio"],
                            capture_output=True, text=True, check=True).stdout
    rows = [line for line in report.splitlines() if "%" in line and not line.startswith("#")]
    print(f"\nshare of all samples of the run (Python start-up and the tables included), top {args.top}:")
    print("\n".join(rows[:args.top]))


if __name__ == "__main__":
    main()
