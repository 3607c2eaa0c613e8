"""The two-disk kernel's CPU time under build options and tracker settings, timed alternately in one process.

Warp compiles CPU kernels with clang at -O2 (``-march=native``, LLVM's inlining thresholds raised;
``warp.config.cpu_compiler_flags``). This study builds the two-disk module again at -O3 (the
module option ``optimization_level``), and runs the simulated 200 Hz tracker off
(``tracking_rate=0``), on the same tiled paper cases (60 s each, the default tolerances), in
alternating rounds, and prints each variant's best kernel time against the default and whether its
summary is bit-identical with the default's (the tracker's columns excepted where it is off).

    python studies/kernel_build_options.py                  # 880 cases, 4 rounds, both cores
    python studies/kernel_build_options.py --quick          # 88 cases, 2 rounds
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

import floewarp  # noqa: E402
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402
from floewarp.kernels import two_disk  # noqa: E402

#: name -> (module options of the two-disk module, simulate keywords)
VARIANTS = {
    "default (-O2)": ({"optimization_level": None}, {}),
    "-O3": ({"optimization_level": 3}, {}),
    "tracker off": ({"optimization_level": None}, {"tracking_rate": 0.0}),
}
TRACKER_COLUMNS = ("v_col_tracked", "tracked")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=880)
    parser.add_argument("--rounds", type=int, default=4)
    parser.add_argument("--threads", type=int, help="CPU threads (default: every core)")
    parser.add_argument("--quick", action="store_true", help="88 cases, 2 rounds")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/kernel_build_options.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    wp.config.quiet = True
    count, rounds = (88, 2) if args.quick else (args.cases, args.rounds)
    cases = tiled_paper_cases(count)
    for name, (options, _) in VARIANTS.items():  # each build once, outside the timing
        wp.set_module_options(options, module=two_disk)
        started = time.perf_counter()
        floewarp.simulate(cases.head(2))
        print(f"{name}: built and loaded in {time.perf_counter() - started:.1f} s", flush=True)
    best, summaries = {}, {}
    for round_ in range(rounds):
        for name, (options, keywords) in VARIANTS.items():
            wp.set_module_options(options, module=two_disk)
            result = floewarp.simulate(cases, rtol=RTOL, atol=ATOL, max_step_periods=MAX_STEP_PERIODS,
                                       threads=args.threads, **keywords)
            best[name] = min(best.get(name, np.inf), result.timings["kernel"])
            summaries[name] = result.summary
            print(f"round {round_ + 1}/{rounds} {name}: kernel {result.timings['kernel']:.3f} s", flush=True)
    wp.set_module_options(VARIANTS["default (-O2)"][0], module=two_disk)
    base_name = next(iter(VARIANTS))
    base = summaries[base_name]
    print(f"\n{count} tiled paper cases, best kernel time of {rounds} rounds:")
    for name in VARIANTS:
        summary = summaries[name]
        columns = [c for c in base.columns if base[c].dtype.kind in "fiub"
                   and not (name == "tracker off" and any(c.startswith(p) for p in TRACKER_COLUMNS))]
        same = all(np.array_equal(base[c].to_numpy(), summary[c].to_numpy(), equal_nan=True) for c in columns)
        print(f"  {name:14s} {best[name]:.3f} s, {best[base_name] / best[name]:.3f} x the default's speed; "
              f"summary bit-identical to the default's{' (tracker columns aside)' if name == 'tracker off' else ''}: {same}")


if __name__ == "__main__":
    main()
