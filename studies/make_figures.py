"""Redraw every figure the documentation shows (docs/figures/), each by the command that makes it.

Each shipped figure comes from one command of floewarp or of a study, run here as its own
process, so that the PNG records that command, floewarp's version and the hashes of the code
that drew it (``floewarp.figures.save_figure``); the PNGs are then copied into docs/figures.
tests/test_docs.py checks that every figure the docs reference was drawn by today's figure code,
or is listed in PENDING with the reason it is not.

    python studies/make_figures.py                    # every figure, about 30 minutes on 2 cores
    python studies/make_figures.py --only regime_probability.png fig12_agreement.png
    python studies/make_figures.py --quick            # each command's quick mode, into floewarp-output/make_figures (not docs/)
    python studies/make_figures.py --list             # which command draws which figure
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "docs" / "figures"


def _floewarp() -> str:
    """The console script of the running interpreter's floewarp (so that a venv's is used unactivated)."""
    beside = Path(sys.executable).parent / "floewarp"
    return str(beside) if beside.exists() else "floewarp"


def _sweep(out: Path, quick: bool) -> list[str]:
    axes = ["--axis", "a_over_s0=0.1:3:8", "--axis", "wavelength_over_D=1.5:15:8:log", "--replicates", "2"] if quick else []
    return [_floewarp(), "sweep", "--out", str(out), "--quiet", *axes]


def _validate(out: Path, quick: bool) -> list[str]:
    return [_floewarp(), "validate", "--out", str(out)] + (["--quick"] if quick else [])


def _study(script: str, *flags: str):
    def command(out: Path, quick: bool) -> list[str]:
        return [sys.executable, f"studies/{script}", "--out", str(out), *flags] + (["--quick"] if quick else [])
    return command


#: The commands, and the shipped figures each draws: {group: (command, {shipped name: name in its output})}.
COMMANDS = {
    "sweep": (_sweep, {"regime_probability.png": "regime_probability.png"}),
    "validate": (_validate, {name: name for name in ("fig10_displacements.png", "fig11_fcol_vcol.png",
                                                     "fig12_agreement.png")}),
    "forcing": (_study("forcing_validation.py"), {"surge_rao_forcing.png": "surge_rao_forcing.png"}),
    "rafting": (_study("rafting_map.py"), {name: name for name in ("rafting_map_slope.png", "rafting_map_potential.png",
                                                                    "rafting_map_pair.png")}),
    "field": (_study("field_scale.py", "--edge-barrier"), {"field_scale.png": "field_scale.png",
                                                           "field_alpha.png": "field_alpha.png"}),
    "calibration": (_study("calibration.py"), {"calibration_marginals.png": "posterior_marginals.png",
                                               "calibration_predictive_checks.png": "predictive_checks.png"}),
}
#: Shipped figures that no command here redraws yet, and why (none today).
PENDING: dict[str, str] = {}
#: The commands' quick modes skip figures that only their full runs draw.
QUICK_SKIPS = {"rafting_map_potential.png", "rafting_map_pair.png"}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", nargs="*", help="shipped figure names to redraw (default: all)")
    parser.add_argument("--quick", action="store_true", help="each command's quick mode, into --out only")
    parser.add_argument("--out", type=Path, default=Path("floewarp-output") / "make_figures",
                        help="where the commands write (relative to the repository, as the PNGs record it)")
    parser.add_argument("--into", type=Path, help=f"where the figures are copied (default {SHIPPED}; none with --quick)")
    parser.add_argument("--list", action="store_true", help="list the figures and their commands")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/make_figures.py {' '.join(sys.argv[1:])}".strip())
    if args.list:
        for group, (command, names) in COMMANDS.items():
            print(f"{', '.join(names)}: {' '.join(command(args.out / group, False))}")
        for name, why in PENDING.items():
            print(f"{name}: not redrawn here: {why}")
        return 0
    known = {name for _, names in COMMANDS.values() for name in names}
    unknown = sorted(set(args.only or ()) - known)
    if unknown:
        parser.error(f"--only {unknown}: not figures of this script; they are {sorted(known)}")
    into = None if args.quick and args.into is None else (args.into or SHIPPED)
    for group, (command, names) in COMMANDS.items():
        wanted = {shipped: made for shipped, made in names.items()
                  if (not args.only or shipped in args.only) and not (args.quick and shipped in QUICK_SKIPS)}
        if not wanted:
            continue
        out = args.out / group
        words = command(out, args.quick)
        started = time.perf_counter()
        print(f"== {', '.join(wanted)}: {' '.join(words)}", flush=True)
        subprocess.run(words, cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
        print(f"   {time.perf_counter() - started:.0f} s", flush=True)
        for shipped, made in wanted.items():
            if not (out / made).exists():
                raise SystemExit(f"{' '.join(words)} did not write {out / made}")
            if into is not None:
                into.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(out / made, into / shipped)
                print(f"   wrote {into / shipped}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
