"""float32 against float64: the statistical agreement of issue 29 §3, and the speed of each build.

Runs one seeded random ensemble of the lab's two-disk experiment (``lab_ensemble``: a/s0 0.1–3,
λ/D 1.5–15 log-uniform, any wave phase, restitution 0.2–0.9, one pair in ten without edge
barriers, so rafting and overwash are in it) three times: float64 at the default tolerances (the
reference), float32 at the tightest tolerances it holds (``SimulateOptions.float32()``), and
float64 at those same tolerances, which separates what the looser tolerances cost from what the
precision costs. For each it reports the regime agreement with the reference, how many cases keep
their collision count, and the two-sample Kolmogorov–Smirnov distance and the median of the
n_collisions, f_col and V_col (per-case mean and largest) distributions, and the kernels' time.

    python studies/float32_agreement.py                         # 10 000 cases on the CPU
    python studies/float32_agreement.py --quick                 # 2 000 cases
    python studies/float32_agreement.py --device cuda --benchmark 1000000   # and 10^6 tiled paper cases

``--benchmark N`` also times N tiled paper cases (``benchmark_cases.tiled_paper_cases``) in each of
the three runs, kernel and end to end. Every build is warmed up on 64 cases before it is timed, so
the kernel times leave out the modules' build.
``tests/test_float32.py`` holds the same ensemble to the issue's thresholds.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.stats import ks_2samp

import floewarp
from floewarp.status import failed
from floewarp.cases import dimensional_wave

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark_cases import tiled_paper_cases  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: The distributions compared, per case: collisions in the record, their frequency over the
#: steady window, and the mean and largest V_col.
COMPARED = ("n_collisions", "f_col", "v_col_mean", "v_col_max")


def lab_ensemble(count: int, seed: int = 29, duration: float = 60.0) -> pd.DataFrame:
    """``count`` random two-disk experiments of the lab set-up (the cases table's defaults but for
    the wave, the restitution and the barriers): amplitude a/s0 uniform on [0.1, 3], wavelength
    λ/D log-uniform on [1.5, 15] (the sweep's default map), wave phase uniform, restitution uniform
    on [0.2, 0.9], edge barriers on nine pairs in ten; records of ``duration`` [s]."""
    rng = np.random.default_rng(seed)
    frame = pd.DataFrame({
        "a_over_s0": rng.uniform(0.1, 3.0, count),
        "wavelength_over_D": np.exp(rng.uniform(np.log(1.5), np.log(15.0), count)),
        "phase": rng.uniform(0.0, 2.0 * np.pi, count),
        "restitution": rng.uniform(0.2, 0.9, count),
        "edge_barrier": rng.uniform(size=count) >= 0.1,
        "duration": duration,
    })
    frame.index = [f"lab_{k}" for k in range(count)]
    return dimensional_wave(frame)


def agreement(reference: pd.DataFrame, candidate: pd.DataFrame) -> dict:
    """How ``candidate``'s summary agrees with ``reference``'s, case by case and in distribution:
    the share of cases in the same regime and with the same collision count, the share with a
    failed status in each, and for each of COMPARED the Kolmogorov–Smirnov distance between the two
    distributions (cases with a value) and both medians."""
    failed_reference = failed(reference["status"])
    failed_candidate = failed(candidate["status"])
    report = {
        "cases": len(reference),
        "regime_agreement": float((reference["regime"] == candidate["regime"]).mean()),
        "same_collision_count": float((reference["n_collisions"] == candidate["n_collisions"]).mean()),
        "failed_reference": float(failed_reference.mean()),
        "failed_candidate": float(failed_candidate.mean()),
    }
    for column in COMPARED:
        a = reference[column].to_numpy(dtype=float)
        b = candidate[column].to_numpy(dtype=float)
        a, b = a[np.isfinite(a)], b[np.isfinite(b)]
        report[column] = {"ks": float(ks_2samp(a, b, method="asymp").statistic), "median_reference": float(np.median(a)),
                          "median_candidate": float(np.median(b)), "mean_reference": float(np.mean(a)),
                          "mean_candidate": float(np.mean(b))}
    return report


def compared_options(**changes) -> dict:
    """The three runs compared: float64 at the defaults (the reference), float32 at its tolerances,
    and float64 at float32's tolerances (what the tolerances alone change)."""
    return {"float64": floewarp.SimulateOptions(**changes),
            "float32": floewarp.SimulateOptions.float32(**changes),
            "float64_at_float32_tolerances": floewarp.SimulateOptions.float32(**changes).replace(precision="float64")}


def run_ensemble(cases: pd.DataFrame, device: str, steady_window: float) -> dict:
    """The three runs of the ensemble, each build warmed up on 64 cases first so that its kernel
    time leaves out the module's build: name → (summary, timings)."""
    results = {}
    for name, options in compared_options(steady_window=steady_window).items():
        floewarp.simulate(cases.head(64), device, options, progress=False)
        result = floewarp.simulate(cases, device, options, progress=False)
        results[name] = (result.summary, result.timings)
    return results


def benchmark(count: int, device: str) -> dict:
    """Kernel and end-to-end cases/s of ``count`` tiled paper cases in each of the three runs
    (each build warmed up first on 64 cases)."""
    cases = tiled_paper_cases(count)
    rates = {}
    for name, options in compared_options().items():
        floewarp.simulate(cases.head(64), device, options, progress=False)
        started = time.perf_counter()
        result = floewarp.simulate(cases, device, options, progress=False)
        wall = time.perf_counter() - started
        rates[name] = {"cases": count, "kernel_s": result.timings["kernel"], "wall_s": wall,
                       "kernel_cases_per_s": count / result.timings["kernel"], "cases_per_s": count / wall,
                       "collisions": int(result.summary["n_collisions"].sum()),
                       "stages_s": {stage: seconds for stage, seconds in result.timings.items() if stage != "threads"}}
    rates["float32_over_float64_kernel"] = rates["float64"]["kernel_s"] / rates["float32"]["kernel_s"]
    rates["float32_over_float64_same_tolerances_kernel"] = (rates["float64_at_float32_tolerances"]["kernel_s"]
                                                            / rates["float32"]["kernel_s"])
    return rates


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--cases", type=int, default=10_000, help="random lab cases (default: %(default)s)")
    parser.add_argument("--duration", type=float, default=60.0, help="record of each case [s] (default: %(default)s)")
    parser.add_argument("--device", default="cpu", help="'cpu' or 'cuda' (default: %(default)s)")
    parser.add_argument("--benchmark", type=int, default=0, help="also time this many tiled paper cases (default: none)")
    parser.add_argument("--quick", action="store_true", help="2 000 cases")
    parser.add_argument("--out", type=Path, default=ROOT / "floewarp-output" / "float32_agreement.json")
    args = parser.parse_args(argv)
    count = 2_000 if args.quick else args.cases
    command = "python studies/float32_agreement.py " + " ".join(sys.argv[1:] if argv is None else argv)
    print(f"reproduce: {command.strip()}")

    cases = lab_ensemble(count, duration=args.duration)
    results = run_ensemble(cases, args.device, args.duration / 2)
    reference = results["float64"][0]
    report = {"command": command.strip(), "device": args.device, "cases": count, "duration_s": args.duration,
              "kernel_s": {name: timings["kernel"] for name, (_summary, timings) in results.items()},
              "agreement": {name: agreement(reference, summary) for name, (summary, _t) in results.items()
                            if name != "float64"}}
    for name, numbers in report["agreement"].items():
        print(f"\n{name} against float64 at the default tolerances, {count} cases:")
        print(f"  regime agreement {numbers['regime_agreement']:.4f}, same collision count "
              f"{numbers['same_collision_count']:.4f}, failed {numbers['failed_candidate']:.4f} "
              f"(reference {numbers['failed_reference']:.4f})")
        for column in COMPARED:
            c = numbers[column]
            print(f"  {column:12s} KS {c['ks']:.4f}  median {c['median_candidate']:.6g} (reference "
                  f"{c['median_reference']:.6g})  mean {c['mean_candidate']:.6g} ({c['mean_reference']:.6g})")
    print("\nkernel time [s]: " + ", ".join(f"{name} {seconds:.3f}" for name, seconds in report["kernel_s"].items()))
    if args.benchmark:
        report["benchmark"] = benchmark(args.benchmark, args.device)
        for name in compared_options():
            b = report["benchmark"][name]
            print(f"{args.benchmark} tiled paper cases, {name}: {b['kernel_cases_per_s']:.4g} cases/s in the kernel, "
                  f"{b['cases_per_s']:.4g} end to end")
        print(f"float32 / float64 kernel speed: {report['benchmark']['float32_over_float64_kernel']:.3f} at each "
              f"one's tolerances, {report['benchmark']['float32_over_float64_same_tolerances_kernel']:.3f} at the same")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(report, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
