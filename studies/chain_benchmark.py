"""Floe-chain throughput in floe-steps per second.

CPU: 10^5 floes (one periodic chain per core, two at least: 2 × 5×10^4 on 2 cores) × 10^4 steps of 1 ms, a regular
1 Hz lab wave at 90 % concentration. GPU: 10^6 and 10^7 floes (chains of 10^5) × 10^4 steps,
with the step captured in a CUDA graph. Also a JONSWAP sea of 32 components (fewer steps).
--profile times each kernel of the step (without the graph) for the largest regular chain set.

The alternative beside it, in the same process: the same periodic chains stepped by a plain
vectorised numpy float64 code of the kind people write (RK4 of Eq. 5 over all floes at once,
then even/odd restitution passes of whole arrays, no time-of-impact correction), on one core.

    python studies/chain_benchmark.py                  # CPU
    python studies/chain_benchmark.py --device cuda    # GPU
    python studies/chain_benchmark.py --quick          # a tenth of the steps
    python studies/chain_benchmark.py --device cuda --profile
    python studies/chain_benchmark.py --forcing-ratio  # slope against the potential and pair forcings, side by side
"""

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

import warp as wp

import floewarp
from floewarp.chains import validate_chains
from floewarp.sea import sea_components


def chains_table(floes, chain_size, steps, sea="regular", forcing="slope"):
    chains = pd.DataFrame({"floe_count": chain_size, "frequency": 1.0, "amplitude": 0.02, "concentration": 0.9,
                           "t_s": 0.0, "duration": steps * 1e-3, "forcing": forcing},
                          index=[f"c{i}" for i in range(max(floes // chain_size, 1))])
    if sea == "jonswap":
        chains = chains.assign(sea="jonswap", hs=0.04, tp=1.0, components=32)
    return chains


def run(floes, chain_size, steps, device, sea="regular", floes_per_thread=None, energy_flows=True, forcing="slope"):
    chains = chains_table(floes, chain_size, steps, sea, forcing)
    floewarp.simulate_chains(chains.assign(duration=2e-3), device=device)  # compile / load first
    result = floewarp.simulate_chains(chains, device=device, floes_per_thread=floes_per_thread, energy_flows=energy_flows)
    rate = result.timings["floe_steps"] / result.timings["kernel"]
    collisions = int(result.summary["collisions"].sum())
    return dict(floes=int(chains["floe_count"].sum()), steps=steps, sea=sea, forcing=forcing, device=device,
                energy_flows=energy_flows,
                seconds=result.timings["kernel"],
                floe_steps_per_second=rate, collisions=collisions, threads=result.timings.get("threads", 1),
                unresolved=int(result.summary["unresolved_contacts"].sum()))


def numpy_rate(floes, chain_size, steps, contact_rounds=2):
    """Floe-steps/s of the numpy alternative on the benchmark's regular-wave chains."""
    row = validate_chains(chains_table(floes, chain_size, steps).iloc[:1]).iloc[0]
    chains, n = max(floes // chain_size, 1), chain_size
    gap = row["diameter"] * (1 / row["concentration"] - 1)
    spacing = row["diameter"] + gap
    length = n * spacing
    sea = sea_components(row, length)  # the chain's own periodic sea
    k, omega = float(sea.wavenumber[0]), float(sea.omega[0])
    coth = 1 / np.tanh(k * row["depth"])
    area = np.pi * row["diameter"] ** 2 / 4
    mass = row["ice_density"] * area * row["thickness"]
    drag = row["water_density"] * row["c_d"] * area
    inertia = mass * (1 + row["c_m"])
    a, g, eps = row["amplitude"], row["gravity"], row["restitution"]
    x = np.tile(np.arange(n) * spacing, (chains, 1))
    v = np.zeros_like(x)

    def acceleration(t, x, v):
        theta = k * x - omega * t
        relative = omega * a * coth * np.sin(theta) - v
        return (-mass * g * a * k * np.cos(theta) + drag * np.abs(relative) * relative) / inertia

    dt = 1e-3
    started = time.perf_counter()
    for step in range(steps):
        t = step * dt
        a1 = acceleration(t, x, v)
        a2 = acceleration(t + dt / 2, x + dt / 2 * v, v + dt / 2 * a1)
        a3 = acceleration(t + dt / 2, x + dt / 2 * (v + dt / 2 * a1), v + dt / 2 * a2)
        a4 = acceleration(t + dt, x + dt * (v + dt / 2 * a2), v + dt * a3)
        x, v = (x + dt / 6 * (6 * v + dt * (a1 + a2 + a3)), v + dt / 6 * (a1 + 2 * (a2 + a3) + a4))
        half = 0.5 * row["diameter"] / np.sqrt(1 + (a * k * np.cos(k * x - omega * (t + dt))) ** 2)
        front_x = np.concatenate([x[:, 1:], x[:, :1] + length], axis=1)
        for _ in range(contact_rounds):
            for parity in (0, 1):
                back = np.arange(parity, n, 2)
                front = (back + 1) % n
                gaps = (front_x[:, back] - half[:, front]) - (x[:, back] + half[:, back])
                v_back, v_front = v[:, back], v[:, front]
                hit = (gaps < 0) & (v_back > v_front)
                mean = 0.5 * (v_back + v_front)
                spread = 0.5 * eps * (v_back - v_front)
                v[:, back] = np.where(hit, mean - spread, v_back)
                v[:, front] = np.where(hit, mean + spread, v_front)
    return chains * n * steps / (time.perf_counter() - started)


def profile(floes, chain_size, steps, device, floes_per_thread=None):
    """Seconds per step of each kernel, from Warp's CUDA-event timing of ungraphed launches."""
    chains = chains_table(floes, chain_size, steps)
    floewarp.simulate_chains(chains.assign(duration=2e-3), device=device, threads=1)
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    floewarp.simulate_chains(chains, device=device, threads=1, floes_per_thread=floes_per_thread, cuda_graph=False)
    results = wp.timing_end()
    kernels = ("advance_regular_floes", "advance_spectral_floes", "detect_contacts", "resolve_pairs",
               "find_clusters", "solve_clusters", "tick")
    per_kernel = {}
    for r in results:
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
    parser.add_argument("--floes-per-thread", type=int, default=None,
                        help="floes per kernel thread (default: 1 on a GPU, 256 on a CPU)")
    parser.add_argument("--forcing-ratio", action="store_true",
                        help="time the regular and the JONSWAP chains under the slope and the potential forcing (and "
                             "the regular ones under the pair forcing), side by side, and print the ratios (issues 20, 28)")
    parser.add_argument("--out", default="floewarp-output/chain_benchmark.json")
    args = parser.parse_args()
    print(f"reproduce: python studies/chain_benchmark.py {' '.join(sys.argv[1:])}".strip())
    if args.profile and not args.device.startswith("cuda"):
        parser.error("--profile times CUDA kernels; it needs --device cuda")
    scale = 10 if args.quick else 1
    if args.forcing_ratio:
        floes = 100_000 if args.device == "cpu" else 1_000_000
        size = floes // max(2, os.cpu_count() or 1) if args.device == "cpu" else 100_000
        records = []
        for sea, steps in (("regular", 2_000 // scale), ("jonswap", 500 // scale)):
            forcings = ("slope", "potential", "pair")
            timed = {forcing: run(floes, size, steps, args.device, sea, args.floes_per_thread, True, forcing)
                     for forcing in forcings}
            ratios = {f"{forcing}_over_slope": timed[forcing]["seconds"] / timed["slope"]["seconds"] for forcing in forcings[1:]}
            records += [*timed.values(), {"sea": sea, **ratios}]
            rates = ", ".join(f"{forcing} {timed[forcing]['floe_steps_per_second']:.3g}" for forcing in forcings)
            shown = ", ".join(f"{name.replace('_over_', ' / ')} {ratio:.2f}" for name, ratio in ratios.items())
            print(f"{floes} floes x {steps} steps, {sea}, {args.device}: {rates} floe-steps/s; kernel time {shown}",
                  flush=True)
    elif args.profile:
        print(f"10000000 floes x {200 // scale} steps, per kernel on {args.device}:")
        records = [{"profile": profile(10_000_000, 100_000, 200 // scale, args.device, args.floes_per_thread)}]
    else:
        if args.device == "cpu":
            # One periodic chain per core (two at least), 10^5 floes in all: 2 x 5x10^4 on this
            # project's 2 cores, 16 x 6250 on the GPU machine's 16.
            size = 100_000 // max(2, os.cpu_count() or 1)
            plan = [(100_000, size, 10_000 // scale, "regular", True), (100_000, size, 10_000 // scale, "regular", False),
                    (100_000, size, 1_000 // scale, "jonswap", True)]
        else:
            plan = [(1_000_000, 100_000, 10_000 // scale, "regular", True), (10_000_000, 100_000, 10_000 // scale, "regular", True),
                    (10_000_000, 100_000, 10_000 // scale, "regular", False), (1_000_000, 100_000, 1_000 // scale, "jonswap", True)]
        records = []
        for floes, chain_size, steps, sea, energy in plan:
            record = run(floes, chain_size, steps, args.device, sea, args.floes_per_thread, energy)
            records.append(record)
            print(f"{record['floes']:>9} floes x {steps} steps, {sea}, energy flows {'on' if energy else 'off'}, "
                  f"{args.device}: {record['floe_steps_per_second']:.3g} floe-steps/s ({record['seconds']:.1f} s, "
                  f"{record['threads']} thread(s), {record['collisions']} collisions, {record['unresolved']} unresolved "
                  "pair-steps)", flush=True)
        alternative = numpy_rate(100_000, 50_000, max(200 // scale, 20))
        best = max(r["floe_steps_per_second"] for r in records if r["sea"] == "regular")
        records.append({"alternative": "numpy, vectorised, one core", "floes": 100_000, "floe_steps_per_second": alternative,
                        "ratio": best / alternative})
        print(f"numpy alternative, 100000 floes, regular: {alternative:.3g} floe-steps/s; "
              f"floewarp on {args.device} (best regular above) is {best / alternative:.1f}x faster")
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(records, indent=2))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
