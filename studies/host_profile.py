"""Where the time of one floewarp.simulate call goes, on the host and in the kernel.

    python studies/host_profile.py 1000000          # cProfile of simulate on 10^6 short (0.3 s) paper cases
    python studies/host_profile.py 1000000 --device cuda --duration 60 --precision float32
                                                    # the same on full records (5.7 collisions each), on a GPU
    python studies/host_profile.py 4000 --kernel    # kernel time, best of 3, of 4 000 full (60 s) paper cases

The second is the A/B measure used for kernel changes: run it at two commits and compare.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import floewarp  # noqa: E402
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("cases", type=int)
    parser.add_argument("--kernel", action="store_true", help="time the kernel on full 60 s cases instead")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--duration", type=float, default=0.3, help="record of each profiled case [s] (default: %(default)s)")
    parser.add_argument("--precision", default="float64", choices=("float64", "float32"))
    parser.add_argument("--sort", default="cumulative", choices=("cumulative", "tottime"))
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/host_profile.py {' '.join(sys.argv[1:] if argv is None else argv)}")
    if args.kernel:
        cases = tiled_paper_cases(args.cases)
        floewarp.simulate(cases.iloc[:4], device=args.device, progress=False)
        best = None
        for _ in range(3):
            result = floewarp.simulate(cases, device=args.device, rtol=RTOL, atol=ATOL, max_step_periods=MAX_STEP_PERIODS,
                                       event_capacity=32, progress=False)
            best = result.timings["kernel"] if best is None else min(best, result.timings["kernel"])
        summary = result.summary
        print(f"kernel {best:.3f} s (best of 3); collisions {int(summary['n_collisions'].sum())}, "
              f"steps {int(summary['steps_accepted'].sum())}")
        return
    cases = tiled_paper_cases(args.cases).assign(duration=args.duration)
    options = floewarp.SimulateOptions.float32() if args.precision == "float32" else floewarp.SimulateOptions()
    floewarp.simulate(cases.iloc[:10], device=args.device, options=options, progress=False)
    started = time.perf_counter()
    profile = cProfile.Profile()
    profile.enable()
    result = floewarp.simulate(cases, device=args.device, options=options, progress=False)
    profile.disable()
    print(f"total {time.perf_counter() - started:.2f} s; stages: "
          + ", ".join(f"{k} {v:.3g}" for k, v in result.timings.items() if isinstance(v, float)))
    pstats.Stats(profile).sort_stats(args.sort).print_stats(25)


if __name__ == "__main__":
    main()
