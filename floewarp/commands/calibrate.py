"""``floewarp calibrate``: ABC-SMC of the unmeasured inputs against the paper."""

from __future__ import annotations

from ..calibration import posterior_summary, run_calibration, skill
from . import say
from .reporting import prepare_out, running_on


def run(args) -> int:
    out = prepare_out(args.out)
    running_on(args.device)
    result, validation, paths = run_calibration(out, args.population, args.generations, args.device, args.seed,
                                                progress=say, forcing=args.forcing,
                                                wave=None if args.own_wave else "shared")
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
