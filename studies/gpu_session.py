"""GPU measurements that belong together, for one device call (writes under --out).

1. Device tables: the paper cases and 2 000 random cases on the GPU, saved as Parquet so that
   studies/device_agreement.py --compare DIR can set them beside a CPU run.
2. Where the time goes in the two-disk kernel: kernel time of 10^5 paper cases against the
   error tolerance and the step cap (steps per case), and the achieved float64 rate.
3. The 256 x 256 x 16 regime map (studies/regime_map.py) on the GPU.

    python studies/gpu_session.py --out DIR
"""

import argparse
import json
import sys
import time
from pathlib import Path

import floewarp
from floewarp.sweep import DEFAULT_AXES, SweepConfig, run_sweep

sys.path.insert(0, str(Path(__file__).resolve().parent))
from benchmark_cases import tiled_paper_cases  # noqa: E402
from device_agreement import agreement_cases  # noqa: E402


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True)
    parser.add_argument("--device", default="cuda:0")
    parser.add_argument("--quick", action="store_true", help="small sizes, to check the script on a CPU")
    args = parser.parse_args()
    print(f"reproduce: python studies/gpu_session.py {' '.join(sys.argv[1:])}".strip())
    profile_cases, map_cells, map_replicates = (2_000, 16, 2) if args.quick else (100_000, 256, 16)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = floewarp.simulate(agreement_cases(args.quick), device=args.device)
    result.summary.to_parquet(out / "gpu_summary.parquet")
    result.events.to_parquet(out / "gpu_events.parquet")

    profile = []
    cases = tiled_paper_cases(profile_cases)
    for rtol, cap in ((1e-8, 1 / 16), (1e-6, 1 / 16), (1e-8, 1 / 4), (1e-6, 1 / 4)):
        run = floewarp.simulate(cases, device=args.device, rtol=rtol, atol=rtol * 1e-2, max_step_periods=cap, event_capacity=8)
        steps = float((run.summary["steps_accepted"] + run.summary["steps_rejected"]).mean())
        profile.append(dict(rtol=rtol, max_step_periods=cap, kernel_seconds=run.timings["kernel"], steps_per_case=steps,
                            cases_per_second=len(cases) / run.timings["kernel"],
                            step_rate=steps * len(cases) / run.timings["kernel"]))
        print(profile[-1], flush=True)
    (out / "profile.json").write_text(json.dumps(profile, indent=2))

    started = time.perf_counter()
    axes = {name: {**spec, "num": map_cells} for name, spec in DEFAULT_AXES.items()}
    sweep = run_sweep(SweepConfig(axes=axes, replicates=map_replicates, out=str(out / "regime_map"), device=args.device,
                                  chunk_cells=16384), progress=False)
    record = dict(cases=sweep["cases"], seconds=time.perf_counter() - started,
                  p=sweep["cells"][["p_I", "p_II", "p_III"]].mean().to_dict())
    (out / "regime_map.json").write_text(json.dumps(record, indent=2))
    print(record)


if __name__ == "__main__":
    main()
