"""Command line: ``floewarp sweep | validate | simulate | chain | attenuate | analyze | calibrate |
devices``.

One function per subcommand (``command_sweep``, ``command_validate``, ``command_simulate``,
``command_chain``, ``command_attenuate``, ``command_analyze``, ``command_calibrate``,
``command_devices``), each a thin layer over the Python API it names; ``build_parser`` declares
the flags. A flag that is also an option of the API takes its default from the API itself
(``SimulateOptions``, the signatures of ``simulate_chains`` and ``attenuate``), so the command
line and Python cannot drift apart. Every check runs before anything is computed or written; a
bad input, option or file gives one line on stderr naming it and exit code 2; Ctrl-C gives one
line (for sweeps, the command that resumes) and exit code 130.
"""

from __future__ import annotations

import argparse
import dataclasses
import inspect
import math
import shlex
import sys
from pathlib import Path

import pandas as pd

from . import experiments as ex
from .attenuation import alpha_resolved, attenuate, floe_layout, write_attenuation
from .calibration import posterior_summary, run_calibration, skill
from .cases import FORCINGS
from .chains import CHAIN_EVENT_SCHEMAS, CHAIN_FLOE_SCHEMAS, CHAIN_SUMMARY_SCHEMAS, simulate_chains
from .device import available_devices, default_device, describe_device
from .engine import check_simulation, simulate
from .input_files import read_table_file
from .measurement_files import MeasurementFileError
from .options import METHODS, SimulateOptions
from .schema import RUN_COLUMNS, SUMMARY_OUTPUT_COLUMNS
from .status import failed
from .sweep import SweepConfig, SweepError, SweepInterrupted, load_toml, run_sweep
from .tables import TableWriteError, check_writable, remove_if_empty, write_table
from .validation import run_validation
from .validity import outside_domain

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130

LABEL_HELP = ("rows are labelled by a column named 'label' or 'case' (or an unnamed first column, as pandas "
              "writes an index), or by the column given with --index-col; otherwise they are numbered from 0. "
              "The delimiter (comma, semicolon or tab) is detected")


class CommandError(Exception):
    """A bad input to a command: printed as one line, exit code 2."""


class _Renamed(argparse.Action):
    """A flag that was renamed: refused with one line naming the new one."""

    def __init__(self, option_strings, dest, new: str, **options):
        self.new = new
        super().__init__(option_strings, dest, **options)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f"{option_string} is not a flag of this command: the number of floes is {self.new} "
                     "(--floes is the per-floe table of `floewarp chain`)")


def _number(text: str, flag: str) -> float:
    """A number of a command-line option; '2pi' and 'pi' are understood."""
    cleaned = text.strip().replace("2pi", repr(2 * math.pi)).replace("pi", repr(math.pi))
    try:
        value = float(cleaned)
    except ValueError:
        raise CommandError(f"{flag}: {text.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise CommandError(f"{flag}: {text.strip()!r} is not a finite number")
    return value


def _integer(text: str, flag: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        raise CommandError(f"{flag}: {text.strip()!r} is not a whole number") from None


def _pairs(items, flag: str) -> dict:
    """NAME=VALUE items of a repeatable flag; a name given twice is refused."""
    pairs = {}
    for item in items or []:
        if "=" not in item:
            raise CommandError(f"{flag} {item!r} must look like NAME=...")
        name, value = (part.strip() for part in item.split("=", 1))
        if name in pairs:
            raise CommandError(f"{flag} {name} is given twice ({pairs[name]!r} and {value!r}); give each name once")
        pairs[name] = value
    return pairs


def _axis_spec(name: str, text: str) -> dict:
    flag = f"--axis {name}"
    if "," in text:
        return {"values": [_number(v, flag) for v in text.split(",")]}
    parts = text.split(":")
    if len(parts) not in (3, 4) or (len(parts) == 4 and parts[3] not in ("log", "linear")):
        raise CommandError(f"{flag}={text!r} must be START:STOP:NUM[:log] or v1,v2,...")
    spec = {"start": _number(parts[0], flag), "stop": _number(parts[1], flag), "num": _integer(parts[2], flag)}
    if len(parts) == 4:
        spec["spacing"] = parts[3]
    return spec


def _uncertain_spec(name: str, text: str) -> dict:
    flag = f"--uncertain {name}"
    if text.startswith("+-") or text.startswith("±"):
        return {"half_width": _number(text.lstrip("+-±"), flag)}
    low, separator, high = text.partition(":")
    if not separator:
        raise CommandError(f"{flag}={text!r} must be LOW:HIGH or +-HALF")
    return {"low": _number(low, flag), "high": _number(high, flag)}


def sweep_config(args):
    """SweepConfig from the TOML file (if any) overridden by the flags (not yet validated)."""
    settings = load_toml(args.config) if args.config else {}
    if args.axis:
        settings["axes"] = {name: _axis_spec(name, value) for name, value in _pairs(args.axis, "--axis").items()}
    if args.fixed:
        settings.setdefault("fixed", {}).update({n: _number(v, f"--fixed {n}") for n, v in _pairs(args.fixed, "--fixed").items()})
    if args.forcing is not None:
        settings.setdefault("fixed", {})["forcing"] = args.forcing
    if args.no_uncertain:
        settings["uncertain"] = {}
    if args.uncertain == ["posterior"]:
        settings["uncertain"] = "posterior"  # the calibration posterior (floewarp.calibration)
    elif args.uncertain:
        if "posterior" in args.uncertain:
            raise CommandError("--uncertain posterior draws every unmeasured input from the calibration posterior; "
                               "it cannot be combined with NAME=LOW:HIGH ranges")
        settings["uncertain"] = {n: _uncertain_spec(n, v) for n, v in _pairs(args.uncertain, "--uncertain").items()}
    for name in ("out", "replicates", "seed", "device", "threads", "workers", "scheduler"):
        if getattr(args, name) is not None:
            settings[name] = getattr(args, name)
    if args.chunk_cells is not None:
        settings["chunk_cells"] = args.chunk_cells
    if args.no_figures:
        settings["figures"] = False
    if args.rtol is not None:
        settings.setdefault("simulate", {})["rtol"] = args.rtol
    known = {f.name for f in dataclasses.fields(SweepConfig)}
    unknown = set(settings) - known
    if unknown:
        raise SweepError(f"unknown sweep setting(s) {sorted(unknown)}; allowed: {sorted(known)}")
    return SweepConfig(**settings)


def _say(line: str):
    print(line, file=sys.stderr, flush=True)


def _running_on(device: str, threads=None):
    _say(f"floewarp: running on {describe_device(device, threads)}")


def _prepare_out(out) -> Path:
    return check_writable(out)


def command_sweep(args) -> int:
    config = sweep_config(args)
    try:
        run_sweep(config, resume=args.resume, progress=not args.quiet, log=print)
    except SweepInterrupted as stopped:
        words = list(args.argv)
        if "--resume" not in words:
            words.append("--resume")
        if "--out" not in words and not any(w.startswith("--out=") for w in words):
            words += ["--out", str(stopped.out)]
        _say(f"floewarp sweep: interrupted after {stopped.done} of {stopped.total} chunks; the finished chunks are "
             f"saved in {stopped.out}. Resume with: floewarp {shlex.join(words)}")
        return EXIT_INTERRUPTED
    return 0


def command_validate(args) -> int:
    out = _prepare_out(args.out)
    _running_on(args.device)
    result = run_validation(out, device=args.device, quick=args.quick)
    table = result["conditions"]
    print(table[["frequency", "a_over_s0", "paper_a_over_s0", "paper_regime", "paper_model_regime", "model_regime",
                 "f_col", "v_col_mean", "regime_ok", "f_col_ok", "v_col_ok"]].to_string(float_format="%.4g"))
    print("a_over_s0: the measured amplitude a_m over s0; paper_a_over_s0: the paper's nominal (target) value")
    print(f"regimes as the paper's basic model: {int(table['regime_ok'].sum())}/{len(table)} with the tuned inputs "
          f"(paper_cases()), {int(table['calibrated_regime_ok'].sum())}/{len(table)} with the calibrated ones "
          f"(calibrated_paper_cases(): calibrated_* columns)")
    print(f"observed regimes (Table I): {int(table['observed_regime_ok'].sum())}/{len(table)} tuned, "
          f"{int(table['calibrated_observed_regime_ok'].sum())}/{len(table)} calibrated "
          f"(forcing {table['calibrated_forcing'].iloc[0]!r}, the better held-out skill)")
    for forcing in ("slope", "potential"):
        if f"{forcing}_calibrated_observed_regime_ok" in table:
            f_checks = table[f"{forcing}_calibrated_f_col_ok"].dropna()
            v_checks = table[f"{forcing}_calibrated_v_col_ok"].dropna()
            print(f"  calibrated under {forcing:9s}: observed regimes {int(table[f'{forcing}_calibrated_observed_regime_ok'].sum())}"
                  f"/{len(table)}, f_col in range {int(f_checks.sum())}/{len(f_checks)}, "
                  f"V_col in range {int(v_checks.sum())}/{len(v_checks)}")
    print(result["fig10"].to_string(float_format="%.4g"))
    print(result["extended"][["regime", "paper_extended_regime", "separation_mean", "paper_separation",
                              "midpoint_drift", "paper_midpoint"]].to_string(float_format="%.4g"))
    print("wrote:")
    for path in result["files"]:
        print(f"  {path}")
    return 0


def command_simulate(args) -> int:
    cases = read_table_file(args.cases, "cases", args.index_col)
    if args.forcing is not None:
        if "forcing" in cases.columns:
            _say(f"floewarp simulate: --forcing {args.forcing} replaces the table's forcing column")
        cases = cases.assign(forcing=args.forcing)
    options = SimulateOptions(method=args.method, rtol=args.rtol, atol=args.atol, dt=args.dt,
                              event_capacity=args.event_capacity)
    check_simulation(cases, args.device, options)
    out = _prepare_out(args.out)
    _running_on(args.device)
    _say(f"floewarp simulate: {len(cases)} cases from {args.cases} (labels: {cases.attrs['labels']})")
    try:
        result = simulate(cases, args.device, options, progress=None if not args.quiet else False)
    except BaseException:
        remove_if_empty(out)
        raise
    paths = result.to_files(out)
    failures = int(failed(result.summary["status"]).sum())
    outside = int(outside_domain(result.summary["domain"]).sum())
    print(f"{len(result.summary)} cases, {len(result.events)} collisions" + (f", {failures} failed (see status)" if failures else "")
          + (f", {outside} outside their physics (see domain)" if outside else "") + "; wrote:")
    for path in paths:
        print(f"  {path}")
    return 0


DEMO_CHAINS = dict(floe_count=[32, 32, 32], frequency=[0.75, 1.0, 1.3], amplitude=0.02, concentration=0.9,
                   restitution=0.8)


def command_chain(args) -> int:
    if args.chains is None:
        chains = pd.DataFrame(DEMO_CHAINS, index=["f0.75", "f1.0", "f1.3"])
        _say("floewarp chain: no chains table given: a demo of three lab-scale periodic chains of 32 disks")
    else:
        chains = read_table_file(args.chains, "chains", args.index_col)
    floes = None
    if args.floes is not None:
        floes = read_table_file(args.floes, "floes", label_columns=()).reset_index(drop=True)
    out = _prepare_out(args.out)
    _running_on(args.device)
    result = simulate_chains(chains, floes, args.device, dt=args.dt, contact_rounds=args.contact_rounds,
                             event_capacity=args.event_capacity, keep_floes=True, progress=not args.quiet)
    written = write_table(result.summary, out, "chains", "chains", CHAIN_SUMMARY_SCHEMAS)
    written += write_table(result.floes, out, "floes", "chain_floes", CHAIN_FLOE_SCHEMAS, index=False)
    if len(result.events):
        written += write_table(result.events, out, "events", "chain_events", CHAIN_EVENT_SCHEMAS, index=False)
    # Impacts (contacts faster than impact_speed, a pair's impacts within merge_radius counted once)
    # are what a sensor on a floe counts; collisions include the chatter of floes in contact.
    print(result.summary[["floe_count", "collisions", "impacts", "impacts_per_floe_per_period", "contact_time_fraction",
                          "v_col_mean", "dissipation_rate", "attenuation_rate", "status"]].to_string(float_format="%.4g"))
    print(f"{result.timings['floe_steps'] / result.timings['kernel']:.3g} floe-steps/s; wrote:")
    for path in written:
        print(f"  {path}")
    return 0


def command_analyze(args) -> int:
    options = ex.DetectionOptions(**{field.name: getattr(args, field.name) for field in dataclasses.fields(ex.DetectionOptions)})
    ex.check_analysis_options(args.direction, args.noise)
    sheet = read_table_file(args.runsheet, "run sheet", label_columns=()).reset_index(drop=True)
    ex.check_runsheet(sheet, args.runsheet.parent)
    if args.figure is not None and args.figure not in set(sheet["run"].astype(str)):
        raise CommandError(f"--figure {args.figure!r} is not a run of {args.runsheet}; its runs are {list(sheet['run'].astype(str))}")
    out = _prepare_out(args.out)
    if args.simulate:
        _running_on(args.device)
    try:
        table = ex.analyze_runs(sheet, args.runsheet.parent, args.direction, simulate_runs=args.simulate,
                                device=args.device, noise=args.noise, figure_run=args.figure, out=out,
                                allow_partial=args.allow_partial, log=_say, options=options)
    except BaseException:
        remove_if_empty(out)
        raise
    written = write_table(table, out, "runs", "runs", (RUN_COLUMNS, SUMMARY_OUTPUT_COLUMNS), index=False)
    print(table.to_string(index=False, float_format="%.4g"))
    print("wrote:")
    for path in written + ([out / f"gap_{args.figure}.png"] if args.figure else []):
        print(f"  {path}")
    return 0


def command_attenuate(args) -> int:
    row = dict(boundary="open", floe_count=args.floe_count, diameter=args.diameter, thickness=args.thickness,
               ice_density=args.ice_density, concentration=args.concentration, restitution=args.restitution,
               c_d=args.c_d, depth=args.depth, t_s=0.0, seed=args.seed)
    if args.frequency is not None:
        row.update(sea="regular", frequency=args.frequency, amplitude=args.amplitude)
    else:
        row.update(sea="jonswap", hs=args.hs, tp=args.tp, components=args.components)
    label = "regular" if args.frequency is not None else f"hs{args.hs:g}_tp{args.tp:g}"
    chains = pd.DataFrame([row], index=[label])
    floes = floe_layout(chains, args.replicates, args.fsd, args.spread, args.fsd_exponent, args.fsd_min, args.fsd_max)
    out = _prepare_out(args.out)
    _running_on(args.device)
    try:
        result = attenuate(chains, floes, args.device, periods=args.periods, average_periods=args.average_periods,
                           floes_per_bin=args.floes_per_bin, replicates=args.replicates, tolerance=args.tolerance,
                           max_iterations=args.max_iterations, progress=_say)
    except BaseException:
        remove_if_empty(out)
        raise
    paths = write_attenuation(result, out)
    summary = result.summary.iloc[0]
    shown = result.alpha[["frequency", "amplitude_in", "amplitude_out", "alpha", "alpha_stderr"]].copy()
    # An α within two standard errors of zero is hidden by the runs' scatter: say so.
    shown["resolved"] = alpha_resolved(shown["alpha"], shown["alpha_stderr"])
    print(shown.to_string(index=False, float_format="%.4g"))
    print(f"incident flux {summary['incident_flux']:.4g} W/m, transmitted {summary['transmitted_flux']:.4g} W/m "
          f"(transmission {summary['transmission']:.3f}) over {summary['length']:.4g} m; dissipation "
          f"{summary['dissipation']:.4g} W/m: collisions {summary['dissipation_collisions']:.3g}, drag "
          f"{summary['dissipation_drag']:.3g}, moorings {summary['dissipation_moorings']:.3g}; energy closure "
          f"{summary['energy_closure']:+.2%}; {summary['impacts_per_floe_per_period']:.3g} impacts per floe per period")
    print(f"physics: steepness ka = {summary['steepness']:.3g}, D / lambda = {summary['d_over_lambda']:.3g} (at the peak); "
          + (f"outside: {summary['domain']}" if summary["domain"] else "inside every assumption of the model"))
    if pd.notna(summary["alpha_exponent"]):
        print(f"alpha = {summary['alpha_prefactor']:.3g} f^{summary['alpha_exponent']:.2f} 1/m "
              "(field studies of the marginal ice zone report exponents of 2 to 4)")
    timings = result.timings
    print(f"cost: {timings['floe_steps']:.3g} floe-steps in {timings['seconds']:.1f} s "
          f"({timings['floe_steps_per_second']:.3g} floe-steps/s, the chain runs {timings['chain_seconds']:.1f} s of it)")
    print(f"{'converged' if summary['converged'] else 'NOT converged'} after {summary['iterations']} iterations; wrote:")
    for path in paths:
        print(f"  {path}")
    return 0


def command_calibrate(args) -> int:
    out = _prepare_out(args.out)
    _running_on(args.device)
    result, validation, paths = run_calibration(out, args.population, args.generations, args.device, args.seed,
                                                progress=_say, forcing=args.forcing)
    print(f"{result.cases} simulated experiments in {result.seconds:.0f} s")
    print(result.generations.to_string(float_format="%.3g"))
    summary = posterior_summary(result.posterior)
    print(summary[["shown_as", "median", "q05", "q95", "unit"]].to_string(float_format="%.4g"))
    scores = skill(validation)
    print(f"regime accuracy: in sample {scores['in_sample_regime_accuracy']:.2f}, "
          f"held out (one frequency group at a time) {scores['held_out_regime_accuracy']:.2f}")
    print(f"use it: floewarp.calibrated(cases, posterior=pandas.read_parquet('{out / 'posterior.parquet'}'), "
          f"forcing={args.forcing!r})")
    print("wrote:")
    for path in paths:
        print(f"  {path}")
    return 0


def command_devices(args) -> int:
    print("\n".join(available_devices()))
    _say(f"default device: {default_device()}")
    return 0


#: The defaults of ``simulate`` (and of a sweep's [simulate] table).
SIMULATE_DEFAULTS = SimulateOptions()


def api_default(function, name: str):
    """The default of keyword ``name`` of the API ``function``: the command line's default for the
    flag that sets it, by construction."""
    return inspect.signature(function).parameters[name].default


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="floewarp", description="Wave-driven collisions of floating disks (Yiew et al. 2017) on Warp.")
    commands = parser.add_subparsers(dest="command", required=True)

    validate = commands.add_parser("validate", help="run the paper's 22 conditions, Figs. 10-13 and the envelope sensitivity; write tables and figures")
    validate.add_argument("--out", default="floewarp-output/validate", help="output folder (default: %(default)s)")
    validate.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    validate.add_argument("--quick", action="store_true", help="thin the sensitivity sweep")
    validate.set_defaults(handler=command_validate)

    run = commands.add_parser("simulate", help="simulate a cases table (.csv or .parquet)",
                              description=f"Simulate every row of a cases table. CSV: {LABEL_HELP}.")
    run.add_argument("cases", type=Path, help="cases table; columns as in floewarp.INPUT_COLUMNS")
    run.add_argument("--index-col", help="the column that labels the cases")
    run.add_argument("--out", default="floewarp-output/simulate", help="output folder (default: %(default)s)")
    run.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    run.add_argument("--method", default=SIMULATE_DEFAULTS.method, choices=sorted(METHODS),
                     help="integrator (default: %(default)s)")
    run.add_argument("--rtol", type=float, default=SIMULATE_DEFAULTS.rtol,
                     help="relative tolerance of dopri5 (default: %(default)s)")
    run.add_argument("--atol", type=float, default=SIMULATE_DEFAULTS.atol,
                     help="absolute tolerance of dopri5 [m, m/s] (default: %(default)s)")
    run.add_argument("--dt", type=float, default=SIMULATE_DEFAULTS.dt, help="fixed step of rk4 [s] (default: %(default)s)")
    run.add_argument("--event-capacity", type=int, default=SIMULATE_DEFAULTS.event_capacity,
                     help="event rows kept per case (default: %(default)s)")
    run.add_argument("--forcing", choices=FORCINGS, help="surge model of every case: 'slope' (Eq. 5) or 'potential' "
                                                         "(linear potential flow; README: which forcing to use) "
                                                         "[default: the table's forcing column, else slope]")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(handler=command_simulate)

    sweep = commands.add_parser(
        "sweep", help="sweep a grid with Monte-Carlo replicates: per-case Parquet parts, per-cell statistics, maps",
        description="Sweep a grid of cases with seeded replicates over uncertain inputs. Default: the lab set-up over "
                    "a/s0 0.1-3 x lambda/D 1.5-15 (64 x 64 cells, 8 replicates). Settings come from --config (TOML), "
                    "then the flags. Units are SI: m, s, Hz, N, N/m, N s/m, rad. Everything is checked before "
                    "anything is written; Ctrl-C stops it and prints the command that resumes it.")
    sweep.add_argument("--config", type=Path, help="TOML file with [sweep], [axes], [fixed], [uncertain], [simulate] tables")
    sweep.add_argument("--out", help="output folder [default: floewarp-output/sweep]")
    sweep.add_argument("--axis", action="append", default=None, metavar="NAME=START:STOP:NUM[:log]",
                       help="an axis (repeatable, each name once; replaces the default axes): an input column [SI] or "
                            "a_over_s0 / wavelength_over_D, e.g. wavelength_over_D=1.5:15:64:log; or NAME=v1,v2,v3")
    sweep.add_argument("--fixed", action="append", default=None, metavar="NAME=VALUE",
                       help="hold an input column at VALUE [SI] for every case, e.g. c_d=0.01 (repeatable)")
    sweep.add_argument("--uncertain", action="append", default=None, metavar="NAME=LOW:HIGH|NAME=+-HALF|posterior",
                       help="draw NAME uniformly on [LOW, HIGH] or within +-HALF of its value [SI] (repeatable; "
                            "replaces the defaults K=+-0.05 N/m, C=+-0.1 N s/m, phase=0:2pi rad, t_s=1:4 s, beta=1.5:2.5); "
                            "'posterior': every unmeasured input (envelope, phase, drag law, restitution, K, C, "
                            "short-wave forces) from a draw of the shipped calibration posterior")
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
    sweep.add_argument("--rtol", type=float, help=f"relative tolerance of the integrator [default: {SIMULATE_DEFAULTS.rtol:g}]")
    sweep.add_argument("--forcing", choices=FORCINGS, help="surge model of every case (a fixed column): 'slope' "
                                                           "(Eq. 5) or 'potential' [default: slope]")
    sweep.add_argument("--no-figures", action="store_true", help="write the tables and the NetCDF only, no PNG maps")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")
    sweep.set_defaults(handler=command_sweep)

    chain = commands.add_parser("chain", help="simulate 1D chains of floes (one row per chain); without a table, a demo",
                                description=f"Simulate chains of floes. CSV: {LABEL_HELP} ('chain' labels too).",
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    chain.add_argument("chains", type=Path, nargs="?", help="chains table (.csv or .parquet); columns as floewarp.CHAIN_COLUMNS")
    chain.add_argument("--index-col", help="the column that labels the chains")
    chain.add_argument("--floes", type=Path, help="optional per-floe table: chain, position [m], diameter [m], mass [kg], velocity [m/s]")
    chain.add_argument("--out", default="floewarp-output/chain", help="output folder")
    chain.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N'")
    chain.add_argument("--dt", type=float, default=api_default(simulate_chains, "dt"), help="fixed step [s]")
    chain.add_argument("--contact-rounds", type=int, default=api_default(simulate_chains, "contact_rounds"),
                       help="even/odd pass rounds per step")
    chain.add_argument("--event-capacity", type=int, default=api_default(simulate_chains, "event_capacity"),
                       help="collision rows kept per chain (0: none)")
    chain.add_argument("--quiet", action="store_true", help="no progress bar")
    chain.set_defaults(handler=command_chain)

    analyze = commands.add_parser("analyze", help="collision tables from tracked runs (QTM TSV) and wave probes, "
                                                  "optionally beside simulations", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    analyze.add_argument("runsheet", type=Path, help="CSV with columns run, tracks (TSV path), probes (optional path), "
                                                     "frequency [Hz], amplitude [m], s0 [m], diameter [m] (optional, "
                                                     "default 0.4); paths relative to the sheet")
    analyze.add_argument("--out", default="floewarp-output/analyze", help="output folder")
    analyze.add_argument("--direction", type=int, default=1, choices=[1, -1], help="+1 if the tracker's x axis points with the waves")
    # Every detection option, its default and its help come from floewarp.experiments.DetectionOptions.
    for field in dataclasses.fields(ex.DetectionOptions):
        flag, default, text = "--" + field.name.replace("_", "-"), field.default, ex.DetectionOptions.HELP[field.name]
        if field.type in ("bool", bool):
            analyze.add_argument(flag, action="store_true", default=default, help=text)
        elif field.name in ex.DetectionOptions.CHOICES:
            analyze.add_argument(flag, default=default, choices=ex.DetectionOptions.CHOICES[field.name], help=text)
        else:
            analyze.add_argument(flag, type=type(default), default=default, help=text)
    analyze.add_argument("--simulate", action="store_true", help="also simulate each run (fitted envelope where probes are given)")
    analyze.add_argument("--noise", type=float, default=0.0, help="noise [m] added to the simulated tracks, in [0, 0.1]")
    analyze.add_argument("--figure", help="run to draw as a Fig. 4-style gap figure")
    analyze.add_argument("--allow-partial", action="store_true", help="analyse tracker files that hold less than the frames their header announces")
    analyze.add_argument("--device", default="cpu", help="device of the simulations")
    analyze.set_defaults(handler=command_analyze)

    attenuation = commands.add_parser(
        "attenuate", help="wave attenuation computed from an open chain of floes (coupled energy balance): alpha(f), a(x)",
        description="Solve the coupled wave energy balance for an open chain of floes under a JONSWAP sea (or a regular "
                    "wave with --frequency): the local amplitude of every component follows from the energy the floes "
                    "take from it. Prints alpha(f), writes the tables and plots a(x) and alpha(f). SI units.",
        formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    attenuation.add_argument("--hs", type=float, default=1.0, help="significant wave height [m]")
    attenuation.add_argument("--tp", type=float, default=8.0, help="peak period [s]")
    attenuation.add_argument("--components", type=int, default=24, help="JONSWAP components")
    attenuation.add_argument("--frequency", type=float, help="a regular wave of this frequency [Hz] instead")
    attenuation.add_argument("--amplitude", type=float, default=0.5, help="amplitude of the regular wave [m]")
    attenuation.add_argument("--depth", type=float, default=200.0, help="water depth [m]")
    attenuation.add_argument("--diameter", type=float, default=2.0, help="mean floe diameter [m]")
    attenuation.add_argument("--fsd", choices=["uniform", "power"], default="uniform", help="floe-size distribution")
    attenuation.add_argument("--spread", type=float, default=0.3, help="uniform FSD: relative half-width")
    attenuation.add_argument("--fsd-exponent", type=float, default=2.0, help="power FSD: exponent of N(>D) ~ D^-exponent")
    attenuation.add_argument("--fsd-min", type=float, help="power FSD: smallest diameter [m] (default diameter/3)")
    attenuation.add_argument("--fsd-max", type=float, help="power FSD: largest diameter [m] (default 3 diameter)")
    attenuation.add_argument("--thickness", type=float, default=0.5, help="floe thickness [m]")
    attenuation.add_argument("--ice-density", type=float, default=917.0, help="ice density [kg/m^3]")
    attenuation.add_argument("--concentration", type=float, default=0.8, help="fraction of the line covered by floes")
    attenuation.add_argument("--restitution", type=float, default=0.5, help="restitution coefficient")
    attenuation.add_argument("--c-d", type=float, default=0.01, help="drag coefficient")
    attenuation.add_argument("--floe-count", type=int, default=150, help="floes in the chain")
    attenuation.add_argument("--floes", action=_Renamed, nargs="?", new="--floe-count",
                           help=argparse.SUPPRESS)  # `floewarp chain --floes` is a file: the count is --floe-count
    attenuation.add_argument("--replicates", type=int, default=api_default(attenuate, "replicates"),
                           help="chains averaged per iteration (other phases and sizes)")
    attenuation.add_argument("--seed", type=int, default=0, help="seed of the phases and floe sizes")
    attenuation.add_argument("--periods", type=float, default=api_default(attenuate, "periods"),
                           help="run length [peak periods]")
    attenuation.add_argument("--average-periods", type=float, default=api_default(attenuate, "average_periods"),
                           help="averaging window [peak periods]")
    attenuation.add_argument("--floes-per-bin", type=int, default=api_default(attenuate, "floes_per_bin"),
                           help="floes per bin of the energy march")
    attenuation.add_argument("--tolerance", type=float, default=api_default(attenuate, "tolerance"),
                           help="convergence, of the flux taken out")
    attenuation.add_argument("--max-iterations", type=int, default=api_default(attenuate, "max_iterations"),
                           help="most chain runs")
    attenuation.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N'")
    attenuation.add_argument("--out", default="floewarp-output/attenuate", help="output folder")
    attenuation.set_defaults(handler=command_attenuate)

    calibrate = commands.add_parser(
        "calibrate", help="calibrate the unmeasured inputs against the paper (ABC-SMC); write the posterior, "
                          "its diagnostics, the cross-validation and figures",
        description="Approximate Bayesian computation (ABC-SMC) of the envelope, phase, drag law, restitution, "
                    "moorings and short-wave forces against every result the paper reports; docs/calibration.md.")
    calibrate.add_argument("--population", type=int, default=1000, help="particles per generation [default: 1000]")
    calibrate.add_argument("--generations", type=int, default=5, help="generations [default: 5]")
    calibrate.add_argument("--seed", type=int, default=0)
    calibrate.add_argument("--device", default="cpu")
    calibrate.add_argument("--out", default="floewarp-output/calibration")
    calibrate.add_argument("--forcing", default=api_default(run_calibration, "forcing"), choices=FORCINGS,
                           help="surge model of every simulated case [default: %(default)s]")
    calibrate.set_defaults(handler=command_calibrate)

    devices = commands.add_parser("devices", help="list the devices Warp sees")
    devices.set_defaults(handler=command_devices)
    return parser


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    try:
        return args.handler(args)
    except KeyboardInterrupt:
        _say(f"floewarp {args.command}: interrupted (Ctrl-C); results not yet written are lost")
        return EXIT_INTERRUPTED
    except (CommandError, MeasurementFileError, TableWriteError, ValueError) as error:
        _say(f"floewarp {args.command}: {error}")
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
