"""Floe-chain throughput in floe-steps per second.

CPU: 10^5 floes (two periodic chains of 5×10^4, one per core) × 10^4 steps of 1 ms, a regular
1 Hz lab wave at 90 % concentration. GPU: 10^6 and 10^7 floes (chains of 10^5) × 10^4 steps,
with the step captured in a CUDA graph. Also a JONSWAP sea of 32 components, which costs 32
sin/cos pairs per stage instead of one per step (fewer steps). --profile times each kernel of
the step (without the graph) for the largest regular chain set.

    python studies/chain_benchmark.py                  # CPU
    python studies/chain_benchmark.py --device cuda    # GPU
    python studies/chain_benchmark.py --quick          # a tenth of the steps
    python studies/chain_benchmark.py --device cuda --profile
"""

import argparse
import json
import sys
from pathlib import Path

import pandas as pd

import floewarp


def chains_table(floes, chain_size, steps, sea="regular"):
    chains = pd.DataFrame({"floe_count": chain_size, "frequency": 1.0, "amplitude": 0.02, "concentration": 0.9,
                           "t_s": 0.0, "duration": steps * 1e-3}, index=[f"c{i}" for i in range(max(floes // chain_size, 1))])
    if sea == "jonswap":
        chains = chains.assign(sea="jonswap", hs=0.04, tp=1.0, components=32)
    return chains


def run(floes, chain_size, steps, device, sea="regular"):
    chains = chains_table(floes, chain_size, steps, sea)
    floewarp.simulate_chains(chains.assign(duration=2e-3), device=device)  # compile / load first
    result = floewarp.simulate_chains(chains, device=device)
    rate = result.timings["floe_steps"] / result.timings["kernel"]
    collisions = int(result.summary["collisions"].sum())
    return dict(floes=int(chains["floe_count"].sum()), steps=steps, sea=sea, device=device, seconds=result.timings["kernel"],
                floe_steps_per_second=rate, collisions=collisions, threads=result.timings.get("threads", 1),
                unresolved=int(result.summary["unresolved_contacts"].sum()))


def profile(floes, chain_size, steps, device):
    """Seconds per step of each kernel, from Warp's CUDA-event timing of ungraphed launches."""
    import warp as wp

    import floewarp.chains as engine

    chains = chains_table(floes, chain_size, steps)
    floewarp.simulate_chains(chains.assign(duration=2e-3), device=device, threads=1)
    engine._CUDA_GRAPHS = False
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    floewarp.simulate_chains(chains, device=device, threads=1)
    results = wp.timing_end()
    engine._CUDA_GRAPHS = True
    per_kernel = {}
    for r in results:
        kernels = ("advance_regular_floes", "advance_spectral_floes", "detect_contacts", "resolve_pairs",
                   "count_unresolved", "tick")
        name = next((k for k in kernels if k in r.name), r.name)
        per_kernel[name] = per_kernel.get(name, 0.0) + r.elapsed / 1000.0 / steps  # ms -> s, per step
    total = sum(per_kernel.values())
    for name, seconds in per_kernel.items():
        print(f"  {name:>18}: {seconds * 1e6:9.1f} us/step  {seconds / floes * 1e9:7.3f} ns/floe-step  ({seconds / total:5.1%})")
    print(f"  {'all kernels':>18}: {total * 1e6:9.1f} us/step -> {floes / total:.3g} floe-steps/s without launch gaps")
    return {name: seconds for name, seconds in per_kernel.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--quick", action="store_true", help="a tenth of the steps")
    parser.add_argument("--profile", action="store_true", help="time each kernel instead (ungraphed)")
    parser.add_argument("--out", default="floewarp-output/chain_benchmark.json")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_benchmark.py {' '.join(sys.argv[1:])}".strip())
    if args.profile and not args.device.startswith("cuda"):
        parser.error("--profile times CUDA kernels; it needs --device cuda")
    scale = 10 if args.quick else 1
    big = 100_000 if args.device == "cpu" else 10_000_000
    if args.profile:
        print(f"{big} floes x {200 // scale} steps, per kernel on {args.device}:")
        records = [{"profile": profile(big, 50_000 if args.device == "cpu" else 100_000, 200 // scale, args.device)}]
    else:
        if args.device == "cpu":
            plan = [(100_000, 50_000, 10_000 // scale, "regular"), (100_000, 50_000, 1_000 // scale, "jonswap")]
        else:
            plan = [(1_000_000, 100_000, 10_000 // scale, "regular"), (10_000_000, 100_000, 10_000 // scale, "regular"),
                    (1_000_000, 100_000, 1_000 // scale, "jonswap")]
        records = []
        for floes, chain_size, steps, sea in plan:
            record = run(floes, chain_size, steps, args.device, sea)
            records.append(record)
            print(f"{record['floes']:>9} floes x {steps} steps, {sea}, {args.device}: {record['floe_steps_per_second']:.3g} "
                  f"floe-steps/s ({record['seconds']:.1f} s, {record['threads']} thread(s), {record['collisions']} collisions, "
                  f"{record['unresolved']} unresolved pair-steps)", flush=True)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(records, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
