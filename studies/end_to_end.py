"""End to end: one floewarp.simulate call on N tiled paper cases, its wall time and each stage.

    python studies/end_to_end.py --cases 2000                          # CPU, every core
    python studies/end_to_end.py --device cuda --cases 1000000 --repeats 3
    python studies/end_to_end.py --device cuda --cases 1000000 --precision float32

The cases and settings are the benchmark's (``studies/benchmark.py``: the paper's 22 conditions
tiled, 60 s records, its tolerances and step cap, 32 logged events per case). Each repeat prints
the wall time, cases/s and ``result.timings``: prepare (checks and packing), upload, kernel,
download, shard_tables (the host's time building each shard's tables, on a GPU while the next
chunk's kernel runs), run (the launch loop, those tables included) and tables (what is left after
the loop: joining the shards' tables in the table's order). A tree without a stage prints "-" for
it, so that earlier source trees can be timed by the same script (``studies/device_tree_ab.sh
--end-to-end``). The best repeat by wall time is the figure.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "studies"))  # benchmark_cases, also under PYTHONSAFEPATH (the GPU machine sets it)

import floewarp  # noqa: E402
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402

STAGES = ("prepare", "upload", "kernel", "download", "shard_tables", "run", "tables")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--cases", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=2)
    parser.add_argument("--precision", default="float64", choices=("float64", "float32"))
    parser.add_argument("--label", default="", help="a name for this tree in the printed lines")
    parser.add_argument("--out", help="JSON record of every repeat")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/end_to_end.py {' '.join(sys.argv[1:] if argv is None else argv)}", flush=True)
    cases = tiled_paper_cases(args.cases)
    if args.precision == "float32":
        options = floewarp.SimulateOptions.float32(max_step_periods=MAX_STEP_PERIODS, event_capacity=32)
    else:
        options = floewarp.SimulateOptions(rtol=RTOL, atol=ATOL, max_step_periods=MAX_STEP_PERIODS, event_capacity=32)
    floewarp.simulate(cases.iloc[:64], device=args.device, options=options, progress=False)  # the module's build
    records = []
    for repeat in range(args.repeats):
        started = time.perf_counter()
        result = floewarp.simulate(cases, device=args.device, options=options, progress=False)
        wall = time.perf_counter() - started
        timings = {name: result.timings.get(name) for name in STAGES}
        records.append({"wall": wall, "cases_per_second": args.cases / wall, **timings,
                        "collisions": int(result.summary["n_collisions"].sum()), "events": len(result.events)})
        stages = ", ".join(f"{name} {value:.3f}" if isinstance(value, float) else f"{name} -"
                           for name, value in timings.items())
        print(f"end-to-end {args.label or 'tree'} {args.precision} {args.cases} cases: {wall:.3f} s, "
              f"{args.cases / wall:.3g} cases/s ({stages}); collisions {records[-1]['collisions']}", flush=True)
    best = min(records, key=lambda record: record["wall"])
    print(f"best {args.label or 'tree'} {args.precision}: {best['wall']:.3f} s, {best['cases_per_second']:.3g} cases/s "
          f"end to end, kernel {best['kernel']:.3f} s ({args.cases / best['kernel']:.3g} cases/s)", flush=True)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps({"device": args.device, "cases": args.cases, "precision": args.precision,
                                              "repeats": records}, indent=1))


if __name__ == "__main__":
    main()
