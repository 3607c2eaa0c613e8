"""Same code, two devices: the paper cases and 2 000 random cases on the CPU and on a GPU.

Every fourth random case has no edge barriers (rafting and overwash, docs/rafting.md), and a
few chains without barriers run on both devices too.

Reports the largest differences in collision counts, times and velocities between devices
(the kernels are identical; only the devices' float64 libm results may differ in the last bit).

    python studies/device_agreement.py --device cuda:0 [--quick]
    python studies/device_agreement.py --device cuda:0 --quick --forcing pair --sensitivity   # the pair forcing

``--forcing potential`` or ``pair`` runs every case and the regular-sea chains under that forcing
(M_s and M_d then come from the forcing's potential flow, so the random cases' are dropped). ``--sensitivity`` also
runs the cases on the CPU with every phase moved by 1e-12 rad, and counts the cases whose
collision count that changes: the devices' differences in the last bits (libm, fused
multiply-adds) can do no more than that.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd

import floewarp
from floewarp.paper import paper_cases


#: The change of every case's phase [rad] of ``--sensitivity``: far below anything physical, about
#: a thousand times a float64 rounding of a phase of order 1.
PHASE_NUDGE = 1e-12


def random_cases(count, seed=1):
    rng = np.random.default_rng(seed)
    return pd.DataFrame({
        "frequency": rng.uniform(0.5, 1.5, count), "amplitude": rng.uniform(0.005, 0.06, count),
        "c_d": rng.uniform(0, 0.1, count), "phase": rng.uniform(0, 2 * np.pi, count),
        "M_d": rng.uniform(0, 0.05, count) * (rng.random(count) < 0.5), "M_s": rng.uniform(0, 0.02, count),
        "edge_barrier": np.arange(count) % 4 != 3,
    }, index=[f"r{i}" for i in range(count)])


def agreement_cases(quick: bool, forcing: str = "slope") -> pd.DataFrame:
    """The 22 paper conditions (inputs only) and 200 or 2 000 random cases, under ``forcing``."""
    cases = pd.concat([paper_cases().drop(columns=[c for c in paper_cases().columns if c.startswith("paper_")]),
                       random_cases(200 if quick else 2000)])
    barrier = cases["edge_barrier"]
    cases = cases.fillna({"phase": 0.0, "M_d": 0.0, "M_s": 0.0}).assign(
        edge_barrier=barrier.where(barrier.notna(), True).astype(bool))
    if forcing != "slope":
        cases = cases.drop(columns=["M_d", "M_s"]).assign(forcing=forcing)
    return cases


def rafting_chains(forcing: str = "slope") -> pd.DataFrame:
    """Periodic chains of lab floes without barriers under steep short waves, and a JONSWAP one."""
    chains = pd.DataFrame({"floe_count": 64, "diameter": 0.4, "thickness": 0.015, "frequency": [1.3, 1.1, 1.0],
                         "amplitude": [0.04, 0.03, 0.02], "sea": ["regular", "regular", "jonswap"], "hs": 0.06,
                         "tp": 0.9, "edge_barrier": False, "duration": 10.0, "boundary": "periodic"},
                        index=["steep", "mid", "jonswap"])
    if forcing == "slope":
        return chains
    return chains.assign(forcing=forcing)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--device", default="cuda:0")
    parser.add_argument("--quick", action="store_true", help="200 random cases instead of 2 000")
    parser.add_argument("--forcing", default="slope", choices=("slope", "potential", "pair"))
    parser.add_argument("--sensitivity", action="store_true",
                        help="also count the cases a 1e-12 rad change of phase moves on the CPU alone")
    parser.add_argument("--out", default="floewarp-output/device_agreement.json")
    parser.add_argument("--compare", help="folder with gpu_summary.parquet and gpu_events.parquet from studies/gpu_session.py")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/device_agreement.py {' '.join(sys.argv[1:])}".strip())
    cases = agreement_cases(args.quick, args.forcing)
    cpu = floewarp.simulate(cases, device="cpu")
    if args.compare:
        # GPU tables written on a GPU host by studies/gpu_session.py (its warp has no CPU compiler).
        gpu = SimpleNamespace(summary=pd.read_parquet(Path(args.compare) / "gpu_summary.parquet"),
                              events=pd.read_parquet(Path(args.compare) / "gpu_events.parquet"))
    else:
        gpu = floewarp.simulate(cases, device=args.device)
    same_count = cpu.summary["n_collisions"] == gpu.summary["n_collisions"]
    record = {"forcing": args.forcing, "cases": len(cases), "same_collision_count": int(same_count.sum()),
              "bit_identical_summary": bool(cpu.summary.equals(gpu.summary))}
    agree = same_count[same_count].index
    a = cpu.events[cpu.events["case"].isin(agree)].reset_index(drop=True)
    b = gpu.events[gpu.events["case"].isin(agree)].reset_index(drop=True)
    record["max_event_time_difference_s"] = float(np.max(np.abs(a["t"] - b["t"]))) if len(a) else 0.0
    record["max_v_col_relative_difference"] = float(np.max(np.abs(a["v_col"] / b["v_col"] - 1))) if len(a) else 0.0
    record["regime_agreement"] = float((cpu.summary["regime"] == gpu.summary["regime"]).mean())
    record["paper_regimes_gpu"] = gpu.summary.loc[paper_cases().index, "regime"].tolist()
    record["differing_cases"] = list(same_count[~same_count].index[:20])
    if args.sensitivity:
        nudged = floewarp.simulate(cases.assign(phase=cases["phase"] + PHASE_NUDGE), device="cpu").summary
        moved = cpu.summary.index[cpu.summary["n_collisions"] != nudged["n_collisions"]]
        record["cpu_phase_nudge_rad"] = PHASE_NUDGE
        record["cpu_cases_the_nudge_moves"] = int(len(moved))
        record["cpu_nudged_cases"] = list(moved[:20])
    free = ~cases["edge_barrier"].to_numpy(dtype=bool)
    record["cases_without_barriers"] = int(free.sum())
    record["same_rafting_count"] = int((cpu.summary["n_rafting"] == gpu.summary["n_rafting"])[free].sum())
    record["max_overwash_fraction_difference"] = float(np.nanmax(np.abs(cpu.summary["overwash_fraction"]
                                                                        - gpu.summary["overwash_fraction"])))
    if not args.compare:
        chains = rafting_chains(args.forcing)
        on_cpu = floewarp.simulate_chains(chains, device="cpu").summary
        on_gpu = floewarp.simulate_chains(chains, device=args.device).summary
        record["chains"] = {label: {column: [float(on_cpu.loc[label, column]), float(on_gpu.loc[label, column])]
                                    for column in ("collisions", "rafting_events", "raft_time_fraction",
                                                   "overwash_fraction", "energy_residual")}
                            for label in chains.index}
    print(json.dumps(record, indent=2))
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(record, indent=2))


if __name__ == "__main__":
    main()
