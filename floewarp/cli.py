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


def _parse_number(text: str) -> float:
    text = text.strip().replace("2pi", str(2 * 3.141592653589793)).replace("pi", str(3.141592653589793))
    return float(text)


def _parse_pairs(items, what):
    pairs = {}
    for item in items or []:
        if "=" not in item:
            raise SystemExit(f"floewarp sweep: --{what} {item!r} must look like NAME=...")
        name, value = item.split("=", 1)
        pairs[name.strip()] = value.strip()
    return pairs


def _axis_spec(text: str) -> dict:
    if "," in text:
        return {"values": [_parse_number(v) for v in text.split(",")]}
    parts = text.split(":")
    if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "linear")):
        raise SystemExit(f"floewarp sweep: axis {text!r} must be START:STOP:NUM[:log] or v1,v2,...")
    spec = {"start": _parse_number(parts[0]), "stop": _parse_number(parts[1]), "num": int(parts[2])}
    if len(parts) == 4:
        spec["spacing"] = parts[3]
    return spec


def _uncertain_spec(text: str) -> dict:
    if text.startswith("+-") or text.startswith("±"):
        return {"half_width": _parse_number(text.lstrip("+-±"))}
    low, _, high = text.partition(":")
    return {"low": _parse_number(low), "high": _parse_number(high)}


def sweep_config(args):
    """SweepConfig from the TOML file (if any) overridden by the flags."""
    from .sweep import SweepConfig, SweepError

    settings = {}
    if args.config:
        try:
            import tomllib
        except ImportError:  # Python 3.10
            import tomli as tomllib
        try:
            document = tomllib.loads(args.config.read_text())
        except (OSError, tomllib.TOMLDecodeError) as error:
            raise SweepError(f"cannot read {args.config}: {error}") from None
        unknown = set(document) - {"sweep", "axes", "fixed", "uncertain", "simulate"}
        if unknown:
            raise SweepError(f"{args.config}: unknown table(s) {sorted(unknown)}; use [sweep], [axes], [fixed], [uncertain], [simulate]")
        settings.update(document.get("sweep", {}))
        for table in ("axes", "fixed", "uncertain", "simulate"):
            if table in document:
                settings[table] = document[table]
    if args.axis:
        settings["axes"] = {name: _axis_spec(value) for name, value in _parse_pairs(args.axis, "axis").items()}
    if args.fixed:
        settings.setdefault("fixed", {}).update({n: _parse_number(v) for n, v in _parse_pairs(args.fixed, "fixed").items()})
    if args.no_uncertain:
        settings["uncertain"] = {}
    if args.uncertain:
        settings["uncertain"] = {n: _uncertain_spec(v) for n, v in _parse_pairs(args.uncertain, "uncertain").items()}
    for name in ("out", "replicates", "seed", "device", "threads", "workers", "scheduler"):
        if getattr(args, name) is not None:
            settings[name] = getattr(args, name)
    if args.chunk_cells is not None:
        settings["chunk_cells"] = args.chunk_cells
    if args.rtol is not None:
        settings.setdefault("simulate", {})["rtol"] = args.rtol
    known = {f.name for f in __import__("dataclasses").fields(SweepConfig)}
    unknown = set(settings) - known
    if unknown:
        raise SweepError(f"unknown sweep setting(s) {sorted(unknown)}; allowed: {sorted(known)}")
    return SweepConfig(**settings)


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

    sweep = commands.add_parser(
        "sweep", help="sweep a grid with Monte-Carlo replicates: per-case Parquet parts, per-cell statistics, maps",
        description="Sweep a grid of cases with seeded replicates over uncertain inputs. Default: the lab set-up over "
                    "a/s0 0.1-3 x lambda/D 1.5-15 (64 x 64 cells, 8 replicates). Settings come from --config (TOML), "
                    "then the flags. Units are SI: m, s, Hz, N, N/m, N s/m, rad.")
    sweep.add_argument("--config", type=Path, help="TOML file with [sweep], [axes], [fixed], [uncertain], [simulate] tables")
    sweep.add_argument("--out", help="output folder [default: floewarp-output/sweep]")
    sweep.add_argument("--axis", action="append", default=None, metavar="NAME=START:STOP:NUM[:log]",
                       help="an axis (repeatable; replaces the default axes): an input column [SI] or a_over_s0 / "
                            "wavelength_over_D, e.g. wavelength_over_D=1.5:15:64:log; or NAME=v1,v2,v3")
    sweep.add_argument("--fixed", action="append", default=None, metavar="NAME=VALUE",
                       help="hold an input column at VALUE [SI] for every case, e.g. c_d=0.01 (repeatable)")
    sweep.add_argument("--uncertain", action="append", default=None, metavar="NAME=LOW:HIGH|NAME=+-HALF",
                       help="draw NAME uniformly on [LOW, HIGH] or within +-HALF of its value [SI] (repeatable; "
                            "replaces the defaults K=+-0.05 N/m, C=+-0.1 N s/m, phase=0:2pi rad, t_s=1:4 s, beta=1.5:2.5)")
    sweep.add_argument("--no-uncertain", action="store_true", help="no Monte-Carlo inputs (replicates are then identical)")
    sweep.add_argument("--replicates", type=int, help="replicates per cell [default: 8]")
    sweep.add_argument("--seed", type=int, help="random seed of the replicates [default: 0]")
    sweep.add_argument("--chunk-cells", type=int, help="cells per chunk, the unit written and resumed [default: 128]")
    sweep.add_argument("--device", help="'cpu', 'cuda', 'cuda:N', 'cuda:all' (every GPU of the host) or a list "
                                        "such as 'cuda:0,cuda:1' [default: cpu]")
    sweep.add_argument("--threads", type=int, help="CPU threads [default: every core]")
    sweep.add_argument("--workers", type=int, help="run chunks on a local dask.distributed cluster of N worker processes")
    sweep.add_argument("--scheduler", help="run chunks on the Dask scheduler at tcp://host:port")
    sweep.add_argument("--resume", action="store_true", help="continue the sweep already in --out after a crash (same configuration; a rerun does the same)")
    sweep.add_argument("--rtol", type=float, help="relative tolerance of the integrator [default: 1e-8]")
    sweep.add_argument("--quiet", action="store_true", help="no progress line")

    chain = commands.add_parser("chain", help="simulate 1D chains of floes (one row per chain); without a table, a demo",
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    chain.add_argument("chains", type=Path, nargs="?", help="chains table (.csv, first column = chain label, or .parquet); "
                                                             "columns as floewarp.CHAIN_COLUMNS")
    chain.add_argument("--floes", type=Path, help="optional per-floe table: chain, position [m], diameter [m], mass [kg], velocity [m/s]")
    chain.add_argument("--out", default="floewarp-output/chain", help="output folder")
    chain.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N'")
    chain.add_argument("--dt", type=float, default=1e-3, help="fixed step [s]")
    chain.add_argument("--contact-rounds", type=int, default=2, help="even/odd pass rounds per step")
    chain.add_argument("--event-capacity", type=int, default=0, help="collision rows kept per chain (0: none)")

    analyze = commands.add_parser("analyze", help="collision tables from tracked runs (QTM TSV) and wave probes, "
                                                  "optionally beside simulations", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    analyze.add_argument("runsheet", type=Path, help="CSV with columns run, tracks (TSV path), probes (optional path), "
                                                     "frequency [Hz], amplitude [m], s0 [m]; paths relative to the sheet")
    analyze.add_argument("--out", default="floewarp-output/analyze", help="output folder")
    analyze.add_argument("--direction", type=int, default=1, choices=[1, -1], help="+1 if the tracker's x axis points with the waves")
    analyze.add_argument("--eps", type=float, default=0.003, help="contact band on the gap [m] (Sec. II C)")
    analyze.add_argument("--method", default="paper", choices=["paper", "apex"], help="detection method")
    analyze.add_argument("--simulate", action="store_true", help="also simulate each run (fitted envelope where probes are given)")
    analyze.add_argument("--noise", type=float, default=0.0, help="noise [m] added to the simulated tracks")
    analyze.add_argument("--figure", help="run to draw as a Fig. 4-style gap figure")
    analyze.add_argument("--device", default="cpu", help="device of the simulations")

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
        elif args.command == "sweep":
            from .sweep import SweepError, run_sweep

            try:
                run_sweep(sweep_config(args), resume=args.resume, progress=not args.quiet)
            except SweepError as error:
                print(f"floewarp sweep: {error}", file=sys.stderr)
                return 2
        elif args.command == "chain":
            import pandas as pd

            from .chains import simulate_chains

            if args.chains is None:
                chains = pd.DataFrame({"floe_count": [32, 32, 32], "frequency": [0.75, 1.0, 1.3], "amplitude": 0.02,
                                       "concentration": 0.9, "restitution": 0.8}, index=["f0.75", "f1.0", "f1.3"])
                print("no chains table given: a demo of three lab-scale periodic chains of 32 disks")
            else:
                chains = _read_table(args.chains)
            floes = None if args.floes is None else _read_table(args.floes).reset_index()
            result = simulate_chains(chains, floes, args.device, dt=args.dt, contact_rounds=args.contact_rounds,
                                     event_capacity=args.event_capacity, keep_floes=True)
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            for name, table in (("chains", result.summary), ("floes", result.floes), ("events", result.events)):
                if len(table):
                    table.to_parquet(out / f"{name}.parquet")
                    table.to_csv(out / f"{name}.csv")
            print(result.summary[["floe_count", "collisions", "collision_rate_per_floe", "v_col_mean", "dissipation_rate",
                                  "attenuation_rate", "status"]].to_string(float_format="%.4g"))
            print(f"{result.timings['floe_steps'] / result.timings['kernel']:.3g} floe-steps/s; wrote {out}/")
        elif args.command == "analyze":
            import pandas as pd

            from .experiments import MeasurementFileError, analyze_runs

            try:
                sheet = pd.read_csv(args.runsheet)
            except (OSError, pd.errors.ParserError) as error:
                print(f"floewarp analyze: cannot read {args.runsheet}: {error}", file=sys.stderr)
                return 2
            out = Path(args.out)
            out.mkdir(parents=True, exist_ok=True)
            try:
                table = analyze_runs(sheet, args.runsheet.parent, args.direction, args.eps, args.simulate, args.device,
                                     method=args.method, noise=args.noise, figure_run=args.figure, out=out)
            except MeasurementFileError as error:
                print(f"floewarp analyze: {error}", file=sys.stderr)
                return 2
            table.to_csv(out / "runs.csv", index=False)
            table.to_parquet(out / "runs.parquet")
            print(table.to_string(index=False, float_format="%.4g"))
            print(f"wrote {out}/runs.csv, runs.parquet" + (f", gap_{args.figure}.png" if args.figure else ""))
        elif args.command == "devices":
            from .device import available_devices

            print("\n".join(available_devices()))
    except ValueError as error:
        print(f"floewarp: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
