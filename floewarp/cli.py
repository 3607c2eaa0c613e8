"""Command line: ``floewarp sweep | validate | simulate | chain | attenuate | analyze | calibrate |
devices``.

``build_parser`` declares every subcommand's flags; each subcommand runs in its own module,
``floewarp.commands.<name>`` (its ``run(args)``), a thin layer over the Python API it names. This
module imports only what the flags need (``floewarp.options``, ``floewarp.detection``: no
pandas, Warp, scipy or matplotlib), and ``main`` imports the one subcommand it runs, so that
``floewarp --help`` and ``floewarp SUBCOMMAND --help`` answer at once. A flag that is also an
option of the API takes its default from the API's record (``SimulateOptions``,
``DetectionOptions``) or, for keyword arguments, from the tables below, which
tests/test_cli.py checks against the functions' signatures, so the command line and Python
cannot drift apart. Every check runs before anything is computed or written; a bad input, option
or file gives one line on stderr naming it and exit code 2; Ctrl-C gives one line (for sweeps,
the command that resumes) and exit code 130.
"""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import importlib
import signal
import sys
import threading
from pathlib import Path

from .commands import EXIT_BAD_INPUT, EXIT_INTERRUPTED, say
from .detection import DetectionOptions
from .options import CALIBRATION_FORCINGS, FLOAT32_TOLERANCES, FORCINGS, METHODS, PRECISIONS, SimulateOptions

LABEL_HELP = ("rows are labelled by a column named 'label' or 'case' (or an unnamed first column, as pandas "
              "writes an index), or by the column given with --index-col; otherwise they are numbered from 0. "
              "The delimiter (comma, semicolon or tab) is detected")
#: The defaults of ``simulate`` (and of a sweep's [simulate] table).
SIMULATE_DEFAULTS = SimulateOptions()
#: The defaults of the keyword arguments of ``simulate_chains``, ``attenuate`` and
#: ``run_calibration`` that are flags (equal to the signatures': tests/test_cli.py).
CHAIN_DEFAULTS = {"dt": 1e-3, "contact_rounds": 2, "event_capacity": 0}
ATTENUATE_DEFAULTS = {"replicates": 4, "periods": 40.0, "average_periods": 20.0, "floes_per_bin": 1, "tolerance": 0.02,
                      "max_iterations": 12}
CALIBRATE_DEFAULTS = {"forcing": "slope"}


class _Renamed(argparse.Action):
    """A flag that was renamed: refused with one line naming the new one."""

    def __init__(self, option_strings, dest, new: str, **options):
        self.new = new
        super().__init__(option_strings, dest, **options)

    def __call__(self, parser, namespace, values, option_string=None):
        parser.error(f"{option_string} is not a flag of this command: the number of floes is {self.new} "
                     "(--floes is the per-floe table of `floewarp chain`)")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="floewarp", description="Wave-driven collisions of floating disks (Yiew et al. 2017) on Warp.")
    commands = parser.add_subparsers(dest="command", required=True)

    validate = commands.add_parser("validate", help="run the paper's 22 conditions, Figs. 10-13 and the envelope sensitivity; write tables and figures")
    validate.add_argument("--out", default="floewarp-output/validate", help="output folder (default: %(default)s)")
    validate.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    validate.add_argument("--quick", action="store_true", help="thin the sensitivity sweep")

    run = commands.add_parser("simulate", help="simulate a cases table (.csv or .parquet)",
                              description=f"Simulate every row of a cases table. CSV: {LABEL_HELP}.")
    run.add_argument("cases", type=Path, help="cases table; columns as in floewarp.INPUT_COLUMNS")
    run.add_argument("--index-col", help="the column that labels the cases")
    run.add_argument("--out", default="floewarp-output/simulate", help="output folder (default: %(default)s)")
    run.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N' (default: %(default)s)")
    run.add_argument("--method", default=SIMULATE_DEFAULTS.method, choices=sorted(METHODS),
                     help="integrator (default: %(default)s)")
    run.add_argument("--precision", default=SIMULATE_DEFAULTS.precision, choices=PRECISIONS,
                     help="the kernel's working precision; time and the wave's phase stay float64 (default: "
                          "%(default)s). float32 agrees in distribution, not case by case (docs/speed.md), and needs "
                          f"--rtol {FLOAT32_TOLERANCES['rtol']:g} --atol {FLOAT32_TOLERANCES['atol']:g} or looser")
    run.add_argument("--rtol", type=float, default=SIMULATE_DEFAULTS.rtol,
                     help="relative tolerance of dopri5 (default: %(default)s)")
    run.add_argument("--atol", type=float, default=SIMULATE_DEFAULTS.atol,
                     help="absolute tolerance of dopri5 [m, m/s] (default: %(default)s)")
    run.add_argument("--dt", type=float, default=SIMULATE_DEFAULTS.dt, help="fixed step of rk4 [s] (default: %(default)s)")
    run.add_argument("--event-capacity", type=int, default=SIMULATE_DEFAULTS.event_capacity,
                     help="event rows kept per case (default: %(default)s)")
    run.add_argument("--forcing", choices=FORCINGS, help="surge model of every case: 'slope' (Eq. 5), 'potential' "
                                                         "(linear potential flow of a lone disk) or 'pair' (of the pair: "
                                                         "shelter, coupled radiation, each disk's drift; docs/pair.md; "
                                                         "docs/forcing.md: which forcing to use) "
                                                         "[default: the table's forcing column, else slope]")
    run.add_argument("--quiet", action="store_true", help="no progress bar")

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
                                                           "(Eq. 5), 'potential' or 'pair' [default: slope]")
    sweep.add_argument("--no-figures", action="store_true", help="write the tables and the NetCDF only, no PNG maps")
    sweep.add_argument("--quiet", action="store_true", help="no progress bar")

    chain = commands.add_parser("chain", help="simulate 1D chains of floes (one row per chain); without a table, a demo",
                                description=f"Simulate chains of floes. CSV: {LABEL_HELP} ('chain' labels too).",
                                formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    chain.add_argument("chains", type=Path, nargs="?", help="chains table (.csv or .parquet); columns as floewarp.CHAIN_COLUMNS")
    chain.add_argument("--index-col", help="the column that labels the chains")
    chain.add_argument("--floes", type=Path, help="optional per-floe table: chain, position [m], diameter [m], mass [kg], velocity [m/s]")
    chain.add_argument("--out", default="floewarp-output/chain", help="output folder")
    chain.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N'")
    chain.add_argument("--dt", type=float, default=CHAIN_DEFAULTS["dt"], help="fixed step [s]")
    chain.add_argument("--contact-rounds", type=int, default=CHAIN_DEFAULTS["contact_rounds"],
                       help="even/odd pass rounds per step")
    chain.add_argument("--event-capacity", type=int, default=CHAIN_DEFAULTS["event_capacity"],
                       help="collision rows kept per chain (0: none)")
    chain.add_argument("--quiet", action="store_true", help="no progress bar")

    analyze = commands.add_parser("analyze", help="collision tables from tracked runs (QTM TSV) and wave probes, "
                                                  "optionally beside simulations", formatter_class=argparse.ArgumentDefaultsHelpFormatter)
    analyze.add_argument("runsheet", type=Path, help="CSV with columns run, tracks (TSV path), probes (optional path), "
                                                     "frequency [Hz], amplitude [m], s0 [m], diameter [m] (optional, "
                                                     "default 0.4); paths relative to the sheet")
    analyze.add_argument("--out", default="floewarp-output/analyze", help="output folder")
    analyze.add_argument("--direction", type=int, default=1, choices=[1, -1], help="+1 if the tracker's x axis points with the waves")
    # Every detection option, its default and its help come from floewarp.detection.DetectionOptions.
    for field in dataclasses.fields(DetectionOptions):
        flag, default, text = "--" + field.name.replace("_", "-"), field.default, DetectionOptions.HELP[field.name]
        if field.type in ("bool", bool):
            analyze.add_argument(flag, action="store_true", default=default, help=text)
        elif field.name in DetectionOptions.CHOICES:
            analyze.add_argument(flag, default=default, choices=DetectionOptions.CHOICES[field.name], help=text)
        else:
            analyze.add_argument(flag, type=type(default), default=default, help=text)
    analyze.add_argument("--simulate", action="store_true", help="also simulate each run (fitted envelope where probes are given)")
    analyze.add_argument("--noise", type=float, default=0.0, help="noise [m] added to the simulated tracks, in [0, 0.1]")
    analyze.add_argument("--figure", help="run to draw as a Fig. 4-style gap figure")
    analyze.add_argument("--allow-partial", action="store_true", help="analyse tracker files that hold less than the frames their header announces")
    analyze.add_argument("--device", default="cpu", help="device of the simulations")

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
    attenuation.add_argument("--replicates", type=int, default=ATTENUATE_DEFAULTS["replicates"],
                           help="chains averaged per iteration (other phases and sizes)")
    attenuation.add_argument("--seed", type=int, default=0, help="seed of the phases and floe sizes")
    attenuation.add_argument("--periods", type=float, default=ATTENUATE_DEFAULTS["periods"],
                           help="run length [peak periods]")
    attenuation.add_argument("--average-periods", type=float, default=ATTENUATE_DEFAULTS["average_periods"],
                           help="averaging window [peak periods]")
    attenuation.add_argument("--floes-per-bin", type=int, default=ATTENUATE_DEFAULTS["floes_per_bin"],
                           help="floes per bin of the energy march")
    attenuation.add_argument("--tolerance", type=float, default=ATTENUATE_DEFAULTS["tolerance"],
                           help="convergence, of the flux taken out")
    attenuation.add_argument("--max-iterations", type=int, default=ATTENUATE_DEFAULTS["max_iterations"],
                           help="most chain runs")
    attenuation.add_argument("--device", default="cpu", help="'cpu', 'cuda' or 'cuda:N'")
    attenuation.add_argument("--out", default="floewarp-output/attenuate", help="output folder")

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
    calibrate.add_argument("--forcing", default=CALIBRATE_DEFAULTS["forcing"], choices=CALIBRATION_FORCINGS,
                           help="surge model of every simulated case [default: %(default)s]")
    calibrate.add_argument("--own-wave", action="store_true",
                           help="fit the wave's envelope (t_s, beta) and phase under this forcing too, instead of "
                                "holding them at the slope calibration's (the wave every forcing shares)")

    commands.add_parser("devices", help="list the devices Warp sees")
    return parser


def main(argv=None) -> int:
    """Run ``floewarp ARGV``: parse the flags, import the subcommand's module and run it."""
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    # The one place a module is imported at run time (docs/architecture.md): the subcommand asked for.
    command = importlib.import_module(f"{__package__}.commands.{args.command}")
    bad_input = importlib.import_module(f"{__package__}.commands.reporting").BAD_INPUT
    with _remembered_interrupts() as interrupted:
        args.interrupted = interrupted
        try:
            code = command.run(args)
            # A command that stopped on the Ctrl-C (the sweep) has said so; one that ran on has not.
            if interrupted.is_set() and code != EXIT_INTERRUPTED:
                say(f"floewarp {args.command}: a Ctrl-C came while Python was cleaning up, too late to stop the "
                    "run; it finished and wrote its results")
            return code
        except KeyboardInterrupt:
            say(f"floewarp {args.command}: interrupted (Ctrl-C); results not yet written are lost")
            return EXIT_INTERRUPTED
        except bad_input as error:
            say(f"floewarp {args.command}: {error}")
            return EXIT_BAD_INPUT


@contextlib.contextmanager
def _remembered_interrupts():
    """Within: Ctrl-C raises KeyboardInterrupt as usual and also sets the event yielded. A Ctrl-C
    that lands in a finalizer (a Warp array's __del__) cannot raise: Python would print "Exception
    ignored ... KeyboardInterrupt" with a traceback and go on. Here it goes on quietly, and the event
    remembers it, so that a long command (the sweep, after each chunk) stops on it all the same.
    Outside the main thread (where no signal handler can be set) only the event is yielded."""
    interrupted = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        yield interrupted
        return

    def on_interrupt(signum, frame):
        interrupted.set()
        raise KeyboardInterrupt

    def unraisable(info):
        if info.exc_type is not None and issubclass(info.exc_type, KeyboardInterrupt):
            return
        previous_hook(info)

    previous_handler = signal.signal(signal.SIGINT, on_interrupt)
    previous_hook, sys.unraisablehook = sys.unraisablehook, unraisable
    try:
        yield interrupted
    finally:
        signal.signal(signal.SIGINT, previous_handler)
        sys.unraisablehook = previous_hook


if __name__ == "__main__":
    sys.exit(main())
