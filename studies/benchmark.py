"""Benchmark: floewarp against the paper's own approach, side by side in one process.

The paper's approach is an ode45 loop, one experiment at a time, with a contact check and a
restart after every collision. Its stand-in here is scipy's solve_ivp (RK45, the same
Dormand–Prince pair) with terminal events, at the same tolerances and step cap as floewarp,
one case at a time (tests/scipy_reference.py). floewarp runs the same paper cases, tiled to
1 000 and 10 000 (each 60 s), on the chosen device. On the CPU, the alternative a CPU user would
write is timed beside it on the same cases: numba, prange over cases, fixed-step RK4 with
bisected contacts (studies/numba_two_disk.py; needs numba, ``pip install ".[bench]"``), with
its agreement with floewarp (equal collision counts, V_col). Prints cases/s, disk-steps/s and
ratios, and writes a JSON record.

    python studies/benchmark.py                   # CPU, every core
    python studies/benchmark.py --device cuda     # GPU sizes 10^3 .. 10^6
    python studies/benchmark.py --quick           # small sizes, a few scipy cases

Then the launch order: the same cases launched in the table's order (``simulate(...,
launch_order="table")``) against the default cost order (grouped by build, costliest first, so
that a GPU warp's cases take as many steps as each other). Last, the potential forcing (issue 20)
and the pair forcing (issue 28) against the slope forcing on the same cases: the ratio of their
kernel times and of their kernel cost per disk-step.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from pathlib import Path

import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "studies"))  # numba_two_disk, also under PYTHONSAFEPATH (the GPU machine sets it)

import floewarp  # noqa: E402
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402
from numba_two_disk import agreement, compile_numba, simulate_numba  # noqa: E402

def time_floewarp(count: int, device: str, repeats: int, threads: int | None, tracking_rate: float = 200.0,
                  forcing: str = "slope", launch_order: str = "cost"):
    cases = tiled_paper_cases(count)
    if forcing != "slope":
        cases = cases.assign(forcing=forcing)
    best = None
    for _ in range(repeats):
        started = time.perf_counter()
        result = floewarp.simulate(cases, device=device, rtol=RTOL, atol=ATOL, max_step_periods=MAX_STEP_PERIODS,
                                   event_capacity=32, threads=threads, tracking_rate=tracking_rate,
                                   launch_order=launch_order)
        elapsed = time.perf_counter() - started
        if best is None or elapsed < best[0]:
            best = (elapsed, result)
    elapsed, result = best
    steps = int(result.summary["steps_accepted"].sum() + result.summary["steps_rejected"].sum())
    return dict(cases=count, seconds=elapsed, kernel_seconds=result.timings["kernel"],
                prepare_seconds=result.timings["prepare"], tables_seconds=result.timings["tables"],
                cases_per_second=count / elapsed, kernel_cases_per_second=count / result.timings["kernel"],
                disk_steps_per_second=2 * steps / result.timings["kernel"], steps_per_case=steps / count,
                threads=result.timings["threads"], collisions=int(result.summary["n_collisions"].sum()),
                summary=result.summary[["n_collisions", "v_col_mean"]])


def time_forcings(count: int, device: str, repeats: int, threads: int | None, tracking_rate: float,
                  forcings=("slope", "potential", "pair")) -> dict:
    """forcing -> ``time_floewarp``'s record (without its summary), the forcings timed one after
    the other in each of ``repeats`` rounds, each keeping its fastest kernel time."""
    best = {}
    for _ in range(repeats):
        for forcing in forcings:
            row = time_floewarp(count, device, 1, threads, tracking_rate, forcing=forcing)
            row.pop("summary")
            if forcing not in best or row["kernel_seconds"] < best[forcing]["kernel_seconds"]:
                best[forcing] = row
    return best


def time_scipy(count: int):
    from scipy_reference import reference_run  # needs scipy (the bench extra), absent on the GPU machine

    cases = tiled_paper_cases(count)
    started = time.perf_counter()
    collisions = 0
    for _, row in cases.iterrows():
        out = reference_run(row.to_dict(), rtol=RTOL, atol=ATOL, method="RK45", max_step_periods=MAX_STEP_PERIODS)
        collisions += len(out["events"])
    elapsed = time.perf_counter() - started
    return dict(cases=count, seconds=elapsed, cases_per_second=count / elapsed, collisions=collisions)


def time_numba(count: int, threads: int | None, floewarp_summary: pd.DataFrame | None, steps_per_period: int):
    """The numba alternative on the same tiled cases, and its agreement with floewarp's summary."""
    compile_numba()
    cases = floewarp.validate_cases(tiled_paper_cases(count))
    started = time.perf_counter()
    table = simulate_numba(cases, steps_per_period=steps_per_period, threads=threads)
    elapsed = time.perf_counter() - started
    row = dict(cases=count, seconds=elapsed, cases_per_second=count / elapsed, steps_per_period=steps_per_period,
               disk_steps_per_second=2 * int(table["steps"].sum()) / elapsed)
    if floewarp_summary is not None:
        match = agreement(table, floewarp_summary)
        row["equal_collision_counts"] = match["same_collision_count"]
        row["v_col_relative_difference_median"] = match["v_col_error_median"]
    return row


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu", help="'cpu' or 'cuda[:N]' (default: %(default)s)")
    parser.add_argument("--sizes", type=int, nargs="*", help="batch sizes (default: 1000 10000 on the CPU; up to 10^6 on CUDA)")
    parser.add_argument("--scipy-cases", type=int, default=44, help="cases timed in the scipy loop (default: %(default)s)")
    parser.add_argument("--threads", type=int, default=None, help="CPU threads for floewarp (default: every core)")
    parser.add_argument("--repeats", type=int, default=2, help="floewarp repeats per size, best kept (default: %(default)s)")
    parser.add_argument("--scaling", action="store_true", help="CPU only: also time each size on 1 thread, for the 1 -> N core speed-up")
    parser.add_argument("--quick", action="store_true", help="sizes 200 and 1000, 8 scipy cases")
    parser.add_argument("--no-numba", action="store_true", help="CPU: leave out the numba alternative")
    parser.add_argument("--tracking-rate", type=float, default=200.0,
                        help="rate of the simulated tracker [Hz], 0 to switch it off (default: %(default)s)")
    parser.add_argument("--numba-steps-per-period", type=int, default=128,
                        help="fixed RK4 steps per wave period of the numba alternative (default: %(default)s)")
    parser.add_argument("--forcing-size", type=int, help="cases of the potential-against-slope kernel timing "
                                                          "(default: the largest size)")
    parser.add_argument("--out", default="floewarp-output/benchmark.json", help="JSON record (default: %(default)s)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/benchmark.py {' '.join(sys.argv[1:])}".strip())
    sizes = args.sizes or ([200, 1000] if args.quick else
                           ([1000, 10000] if args.device == "cpu" else [1000, 10000, 100000, 1000000]))
    scipy_cases = 8 if args.quick else args.scipy_cases

    floewarp.simulate(tiled_paper_cases(4), device=args.device)  # compile or load the kernel first
    record = dict(device=args.device, host=platform.node(), cpu_count=os.cpu_count(), rtol=RTOL, atol=ATOL,
                  max_step_periods=MAX_STEP_PERIODS, floewarp=[], scipy=None)
    print(f"scipy solve_ivp RK45 + events, one case at a time: {scipy_cases} cases ...", flush=True)
    try:
        record["scipy"] = time_scipy(scipy_cases)
    except ImportError as error:  # a GPU host without scipy: floewarp's own figures still come
        print(f"  left out: {error}")
        scipy_rate = float("nan")
    else:
        scipy_rate = record["scipy"]["cases_per_second"]
        print(f"  {scipy_rate:.3g} cases/s ({record['scipy']['seconds']:.1f} s)")
    for size in sizes:
        row = time_floewarp(size, args.device, args.repeats, args.threads, args.tracking_rate)
        summary = row.pop("summary")
        row["ratio_to_scipy"] = row["cases_per_second"] / scipy_rate
        record["floewarp"].append(row)
        print(f"floewarp {args.device} {size:>8} cases: {row['cases_per_second']:.4g} cases/s end to end "
              f"({row['kernel_cases_per_second']:.4g} in the kernel, {row['disk_steps_per_second']:.3g} disk-steps/s, "
              f"{row['threads']} thread(s)); {row['ratio_to_scipy']:.0f}x the scipy loop; stages: prepare "
              f"{row['prepare_seconds']:.3g} s, kernel {row['kernel_seconds']:.3g} s, tables {row['tables_seconds']:.3g} s", flush=True)
        if args.device == "cpu" and not args.no_numba:
            try:
                alt = time_numba(size, args.threads, summary, args.numba_steps_per_period)
            except ImportError as error:
                print(f"numba alternative left out: {error}")
                args.no_numba = True
            else:
                alt["floewarp_over_numba"] = row["cases_per_second"] / alt["cases_per_second"]
                record.setdefault("numba", []).append(alt)
                print(f"numba prange RK4 ({alt['steps_per_period']} steps/period) {size:>8} cases: {alt['cases_per_second']:.4g} "
                      f"cases/s, {alt['disk_steps_per_second']:.3g} disk-steps/s; floewarp is {alt['floewarp_over_numba']:.1f}x "
                      f"faster; equal collision counts in {alt['equal_collision_counts']:.1%} of cases, median |V_col| "
                      f"difference {alt['v_col_relative_difference_median']:.2g}", flush=True)
    # The launch order: the tiled conditions in the table's order put cases of 1 000 and 4 000
    # steps side by side in a warp; the cost order (the default) groups like with like.
    size = args.forcing_size or sizes[-1]
    ordered = time_floewarp(size, args.device, args.repeats, args.threads, args.tracking_rate)
    plain = time_floewarp(size, args.device, args.repeats, args.threads, args.tracking_rate, launch_order="table")
    ordered.pop("summary"), plain.pop("summary")
    record["launch_order"] = dict(cases=size, cost=ordered, table=plain,
                                  kernel_time_ratio=plain["kernel_seconds"] / ordered["kernel_seconds"],
                                  end_to_end_ratio=plain["seconds"] / ordered["seconds"])
    print(f"launch order, {size} paper cases: table order / cost order kernel time "
          f"{record['launch_order']['kernel_time_ratio']:.3f}, end to end {record['launch_order']['end_to_end_ratio']:.3f} "
          f"(cost {ordered['kernel_seconds']:.3g} s, table {plain['kernel_seconds']:.3g} s in the kernel)", flush=True)
    # The potential forcing's kernel cost against the slope forcing's, on the same cases (issue 20:
    # within 1.2x). Adaptive steps differ between the two models, so the cost per disk-step is the
    # kernel's own figure; the kernel time is what a user waits.
    # The pair forcing (issue 28: within 1.5x of slope per case), following each pair's mean gap.
    # The three forcings alternate round by round, so that a slow spell of a shared machine falls on
    # each of them, and each keeps its best round.
    timed = time_forcings(size, args.device, args.repeats, args.threads, args.tracking_rate)
    slope, potential, pair = timed["slope"], timed["potential"], timed["pair"]
    record["forcing"] = dict(cases=size, slope=slope, potential=potential, pair=pair)
    for name, timed in (("potential", potential), ("pair", pair)):
        ratios = dict(kernel_time_ratio=timed["kernel_seconds"] / slope["kernel_seconds"],
                      per_step_ratio=slope["disk_steps_per_second"] / timed["disk_steps_per_second"],
                      steps_ratio=timed["steps_per_case"] / slope["steps_per_case"])
        record["forcing"][f"{name}_over_slope"] = ratios
        print(f"forcing, {size} paper cases: {name} / slope kernel time {ratios['kernel_time_ratio']:.3f}, "
              f"per disk-step {ratios['per_step_ratio']:.3f}, steps {ratios['steps_ratio']:.3f} "
              f"(slope {slope['kernel_seconds']:.3g} s, {name} {timed['kernel_seconds']:.3g} s in the kernel)", flush=True)
    if args.scaling and args.device == "cpu":
        record["scaling"] = []
        for row in record["floewarp"]:
            single = time_floewarp(row["cases"], "cpu", args.repeats, 1)
            speedup = single["seconds"] / row["seconds"]
            record["scaling"].append(dict(cases=row["cases"], one_thread=single["cases_per_second"],
                                          all_threads=row["cases_per_second"], threads=row["threads"], speedup=speedup))
            print(f"scaling {row['cases']:>8} cases: 1 thread {single['cases_per_second']:.4g} cases/s, "
                  f"{row['threads']} threads {row['cases_per_second']:.4g} cases/s: {speedup:.2f}x", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
