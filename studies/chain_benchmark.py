"""Floe-chain throughput in floe-steps per second.

CPU: 10^5 floes (two periodic chains of 5×10^4, one per core) × 10^4 steps of 1 ms, a regular
1 Hz lab wave at 90 % concentration. GPU: 10^6 and 10^7 floes (chains of 10^5) × 1000 steps,
with the step captured in a CUDA graph. Also a JONSWAP sea of 32 components, which costs 32
sin/cos pairs per stage instead of one per step.

    python studies/chain_benchmark.py                  # CPU
    python studies/chain_benchmark.py --device cuda    # GPU
    python studies/chain_benchmark.py --quick
"""

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

import floewarp


def run(floes, chain_size, steps, device, sea="regular"):
    chains = pd.DataFrame({"floe_count": chain_size, "frequency": 1.0, "amplitude": 0.02, "concentration": 0.9,
                           "t_s": 0.0, "duration": steps * 1e-3}, index=[f"c{i}" for i in range(max(floes // chain_size, 1))])
    if sea == "jonswap":
        chains = chains.assign(sea="jonswap", hs=0.04, tp=1.0, components=32)
    floewarp.simulate_chains(chains.assign(duration=2e-3), device=device)  # compile / load first
    result = floewarp.simulate_chains(chains, device=device)
    rate = result.timings["floe_steps"] / result.timings["kernel"]
    collisions = int(result.summary["collisions"].sum())
    return dict(floes=int(chains["floe_count"].sum()), steps=steps, sea=sea, device=device, seconds=result.timings["kernel"],
                floe_steps_per_second=rate, collisions=collisions, threads=result.timings.get("threads", 1))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--quick", action="store_true", help="a tenth of the steps")
    parser.add_argument("--out", default="floewarp-output/chain_benchmark.json")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_benchmark.py {' '.join(sys.argv[1:])}".strip())
    scale = 10 if args.quick else 1
    if args.device == "cpu":
        plan = [(100_000, 50_000, 10_000 // scale, "regular"), (100_000, 50_000, 1_000 // scale, "jonswap")]
    else:
        plan = [(1_000_000, 100_000, 1000 // scale, "regular"), (10_000_000, 100_000, 1000 // scale, "regular"),
                (1_000_000, 100_000, 1000 // scale, "jonswap")]
    records = []
    for floes, chain_size, steps, sea in plan:
        record = run(floes, chain_size, steps, args.device, sea)
        records.append(record)
        print(f"{record['floes']:>9} floes x {steps} steps, {sea}, {args.device}: {record['floe_steps_per_second']:.3g} "
              f"floe-steps/s ({record['seconds']:.1f} s, {record['threads']} thread(s), {record['collisions']} collisions)",
              flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(records, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
