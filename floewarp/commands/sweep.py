"""``floewarp sweep``: a grid of cases with seeded replicates, from a TOML file and the flags."""

from __future__ import annotations

import dataclasses
import math
import shlex

from ..sweep import SweepConfig, SweepError, SweepInterrupted, load_toml, run_sweep
from . import EXIT_INTERRUPTED, CommandError, say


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


def run(args) -> int:
    config = sweep_config(args)
    try:
        run_sweep(config, resume=args.resume, progress=not args.quiet, log=print,
                  interrupted=getattr(args, "interrupted", None))
    except SweepInterrupted as stopped:
        words = list(args.argv)
        if "--resume" not in words:
            words.append("--resume")
        if "--out" not in words and not any(w.startswith("--out=") for w in words):
            words += ["--out", str(stopped.out)]
        say(f"floewarp sweep: interrupted after {stopped.done} of {stopped.total} chunks; the finished chunks are "
             f"saved in {stopped.out}. Resume with: floewarp {shlex.join(words)}")
        return EXIT_INTERRUPTED
    return 0
