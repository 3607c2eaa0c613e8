"""Command line: ``floewarp validate``, ``floewarp simulate``, ``floewarp devices``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _read_table(path: Path):
    import pandas as pd

    if path.suffix == ".parquet":
        return pd.read_parquet(path)
    if path.suffix == ".csv":
        return pd.read_csv(path, index_col=0)
    raise SystemExit(f"floewarp: cannot read {path}: use a .csv (first column = case label) or .parquet file")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="floewarp", description="Wave-driven collisions of floating disks (Yiew et al. 2017) on Warp.")
    commands = parser.add_subparsers(dest="command", required=True)

    validate = commands.add_parser("validate", help="run the paper's 22 conditions, Figs. 10-13 and the envelope sensitivity; write tables and figures")
    validate.add_argument("--out", default="floewarp-output/validate", help="output folder (default: %(default)s)")
    validate.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    validate.add_argument("--quick", action="store_true", help="thin the sensitivity sweep")

    run = commands.add_parser("simulate", help="simulate a cases table (.csv with the case label first, or .parquet)")
    run.add_argument("cases", type=Path, help="cases table; columns as in floewarp.INPUT_COLUMNS")
    run.add_argument("--out", default="floewarp-output/simulate", help="output folder (default: %(default)s)")
    run.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    run.add_argument("--method", default="dopri5", choices=["dopri5", "rk4"], help="integrator (default: %(default)s)")
    run.add_argument("--rtol", type=float, default=1e-8, help="relative tolerance of dopri5 (default: %(default)s)")
    run.add_argument("--atol", type=float, default=1e-10, help="absolute tolerance of dopri5 [m, m/s] (default: %(default)s)")
    run.add_argument("--dt", type=float, default=1e-3, help="fixed step of rk4 [s] (default: %(default)s)")
    run.add_argument("--event-capacity", type=int, default=256, help="event rows kept per case (default: %(default)s)")

    commands.add_parser("devices", help="list the devices Warp sees")

    args = parser.parse_args(argv)
    try:
        if args.command == "validate":
            from .validation import run_validation

            result = run_validation(args.out, device=args.device, quick=args.quick)
            table = result["conditions"]
            print(table[["frequency", "a_over_s0", "paper_regime", "paper_model_regime", "model_regime",
                         "f_col", "v_col_mean", "regime_ok", "f_col_ok", "v_col_ok"]].to_string(float_format="%.4g"))
            print(f"regimes as the paper's basic model: {int(table['regime_ok'].sum())}/{len(table)}")
            print(result["fig10"].to_string(float_format="%.4g"))
            print(result["extended"][["regime", "paper_extended_regime", "separation_mean", "paper_separation",
                                      "midpoint_drift", "paper_midpoint"]].to_string(float_format="%.4g"))
            print("wrote:")
            for path in result["files"]:
                print(f"  {path}")
        elif args.command == "simulate":
            from .engine import simulate

            result = simulate(_read_table(args.cases), device=args.device, method=args.method, rtol=args.rtol,
                              atol=args.atol, dt=args.dt, event_capacity=args.event_capacity)
            paths = result.to_files(args.out)
            print(f"{len(result.summary)} cases, {len(result.events)} collisions; wrote:")
            for path in paths:
                print(f"  {path}")
        elif args.command == "devices":
            from .device import available_devices

            print("\n".join(available_devices()))
    except ValueError as error:
        print(f"floewarp: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
