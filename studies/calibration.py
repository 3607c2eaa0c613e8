"""The calibration of what the paper did not measure (floewarp.calibration), in full.

ABC-SMC against everything the paper reports (regimes, f_col and V_col ranges and values, the Fig. 10
pair, the Fig. 13 separations), the leave-one-frequency-out cross-validation, the bias of the
tracked V_col over the instantaneous one, and a coverage check on synthetic results made by the
model itself at known inputs drawn from the posterior. Writes the posterior (Parquet) and its
diagnostics and figures, and with --ship copies the posterior into the package
(floewarp/data/posterior.parquet, or posterior_potential.parquet under --forcing potential) with its
held-out skill (floewarp/data/calibration_skill.json), which floewarp.calibrated reads: it uses
the forcing whose calibration predicts the held-out frequencies better.

    python studies/calibration.py --quick                # 60 particles x 3 generations, no coverage, about 30 s
    python studies/calibration.py --ship                 # 1000 x 5 (about 2 x 10^5 simulated experiments), 3 coverage truths
    python studies/calibration.py --ship --forcing potential --coverage 0   # the potential forcing's floe, on slope's wave
    python studies/calibration.py --ship --forcing pair --coverage 0        # the pair forcing's floe, on slope's wave

The wave (t_s, beta, phase) is fitted once, under the slope forcing (the paper's model), and every
other forcing is calibrated with it held at that fit's point estimate (floewarp.calibration.shared_wave),
fitting its floe's parameters alone; --own-wave fits the wave under that forcing too. Run the slope
calibration first: the others read its shipped posterior.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp
from floewarp import calibration, paper
from floewarp.cases import INPUT_COLUMNS
from floewarp.sweep.config import DEFAULT_UNCERTAIN
from floewarp.tables import write_table


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--population", type=int, help="accepted particles per generation (default 1000; quick 64)")
    parser.add_argument("--generations", type=int, help="default 5; quick 3")
    parser.add_argument("--coverage", type=int, help="synthetic truths of the coverage check (default 3; quick 0)")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", default="floewarp-output/calibration")
    parser.add_argument("--ship", action="store_true", help="copy the posterior into floewarp/data/ (posterior.parquet, "
                                                            "or posterior_potential.parquet with --forcing potential)")
    parser.add_argument("--forcing", default="slope", choices=calibration.CALIBRATION_FORCINGS,
                        help="surge model of every simulated case (default: slope, Eq. 5)")
    parser.add_argument("--own-wave", action="store_true", help="fit t_s, beta and phase under this forcing too "
                                                                "(default: the slope calibration's, shared)")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/calibration.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip(), flush=True)
    population = args.population or (64 if args.quick else 1000)
    generations = args.generations or (3 if args.quick else 5)
    truths = args.coverage if args.coverage is not None else (0 if args.quick else 3)
    out = Path(args.out)
    started = time.perf_counter()
    wave = None if args.own_wave or args.forcing == calibration.WAVE_FORCING else calibration.shared_wave()
    print(f"the wave: {'fitted here' if wave is None else f'held at the shipped slope calibration: {wave}'}", flush=True)
    if truths and args.forcing != "slope":
        # calibration.coverage draws its synthetic truths under the slope forcing.
        print(f"coverage check skipped: it is written for the slope forcing, not {args.forcing!r}", flush=True)
        truths = 0
    result, validation, paths = calibration.run_calibration(out, population, generations, args.device, args.seed,
                                                            progress=lambda line: print(line, flush=True),
                                                            forcing=args.forcing, wave=wave)
    print(f"\n{result.cases} simulated experiments ({len(result.particles)} particles x 22 conditions) in "
          f"{result.seconds:.0f} s on {args.device}")
    print(result.generations.to_string(float_format="%.3g"))
    summary = calibration.posterior_summary(result.posterior)
    print("\nposterior (weighted median, 90 % interval, and the point estimate: the particle closest to the paper):")
    print(summary[["shown_as", "median", "q05", "q95", "point_estimate", "prior_low", "prior_high", "unit"]].to_string(float_format="%.4g"))
    scores = calibration.skill(validation)
    print("\nskill (leave one frequency group out):")
    for kind in ("in_sample", "held_out"):
        print(f"  {kind:9s}: regime accuracy {scores[f'{kind}_regime_accuracy']:.2f}, median |f_col error| "
              f"{scores[f'{kind}_f_col_error_median']:.1%}, median |V_col error| {scores[f'{kind}_v_col_error_median']:.1%}; "
              f"inside the stated ranges: f_col {scores[f'{kind}_f_col_in_range'] * scores[f'{kind}_f_col_checks']:.0f} of "
              f"{scores[f'{kind}_f_col_checks']}, V_col {scores[f'{kind}_v_col_in_range'] * scores[f'{kind}_v_col_checks']:.0f} of "
              f"{scores[f'{kind}_v_col_checks']}")
    missed = validation[~validation["held_out_regime_ok"]]
    print(f"  held-out regimes missed: {', '.join(f'{c} ({r} for {p})' for c, r, p in zip(missed.index, missed['held_out_regime'], missed['paper_regime'])) or 'none'}")

    today = todays_sweep_skill(validation, 32 if args.quick else 128, args.device, args.seed)
    print(f"\ntoday's default sweep inputs (c_d = 0.005, ε = 1, K, C, φ0, t_s, β drawn from DEFAULT_UNCERTAIN), "
          f"{today.attrs['replicates']} draws per paper condition: regime accuracy {today['today_regime_ok'].mean():.2f} "
          f"(calibrated, held out: {validation['held_out_regime_ok'].mean():.2f}), median |f_col error| "
          f"{today['today_f_col_error'].abs().median():.1%}, median |V_col error| {today['today_v_col_error'].abs().median():.1%}; "
          f"inside the stated ranges: f_col {int(today['today_f_col_in_range'].sum())} of {int(today['today_f_col_in_range'].notna().sum())}, "
          f"V_col {int(today['today_v_col_in_range'].sum())} of {int(today['today_v_col_in_range'].notna().sum())}")
    paths += write_table(today, out, "todays_sweep_skill", "todays_sweep_skill", (), index=True)

    bias = calibration.tracking_bias(args.device)
    print(f"\ntracked V_col over instantaneous, {len(bias)} paper cases with collisions: mean {bias['bias'].mean():+.1%}, "
          f"median {bias['bias'].median():+.1%}, range {bias['bias'].min():+.1%} to {bias['bias'].max():+.1%}")
    paths += write_table(bias, out, "vcol_tracking_bias", "vcol_tracking_bias",
                         ({"bias": ("-", "v_col_tracked_mean / v_col_mean - 1")},))

    if truths:
        rng = np.random.default_rng(args.seed + 1)
        weights = result.posterior["weight"].to_numpy()
        drawn = result.posterior.iloc[rng.choice(len(result.posterior), truths, p=weights / weights.sum())]
        check = calibration.coverage(drawn, max(population // 4, 64), max(generations - 1, 2), args.device, args.seed,
                                     progress=lambda line: print(line, flush=True))
        per = check.groupby("parameter")[["covered", "width_over_prior"]].mean()
        print(f"\ncoverage of the 90 % intervals over {truths} synthetic truths: {check['covered'].mean():.0%} "
              f"({int(check['covered'].sum())} of {len(check)})")
        print(per.to_string(float_format="%.2f"))
        paths += write_table(check, out, "coverage", "calibration_coverage",
                             ({"covered": ("-", "truth inside the 90 % interval"),
                               "width_over_prior": ("-", "90 % interval width over the prior's")},), index=False)
    if args.ship:
        data = Path(calibration.__file__).resolve().parent / "data"
        target = data / calibration.POSTERIOR_FILES[args.forcing]
        shutil.copyfile(out / "posterior.parquet", target)
        # The held-out skill beside it: floewarp.calibrated chooses the forcing by it.
        skills = calibration.shipped_skill()
        skills[args.forcing] = {**scores, "command": f"python studies/calibration.py {' '.join(sys.argv[1:] if argv is None else argv)}",
                                "wave": "fitted" if wave is None else {"held_at": wave, "from": "slope"}}
        (data / calibration.SKILL_FILE).write_text(json.dumps(skills, indent=2, sort_keys=True) + "\n")
        paths += [target, data / calibration.SKILL_FILE]
        print(f"shipped; floewarp.calibrated now uses forcing = {calibration.preferred_forcing(skills)!r}")
    print(f"\nwall time {time.perf_counter() - started:.0f} s; wrote:")
    for path in paths:
        print(f"  {path}")


def todays_sweep_skill(validation: pd.DataFrame, replicates: int, device: str, seed: int) -> pd.DataFrame:
    """The baseline the posterior must match to become the default sweep: each paper condition run
    ``replicates`` times with today's default sweep inputs (every input at its default, c_d = 0.005
    and ε = 1 among them, and K, C, φ0, t_s, β drawn uniformly from DEFAULT_UNCERTAIN), its most
    probable regime against the observed one. Nothing is fitted, so this is out-of-sample skill."""
    observed = calibration.observations()
    rng = np.random.default_rng(seed)
    rows = observed.loc[observed.index.repeat(replicates), ["frequency", "amplitude"]].reset_index()
    for name, spec in DEFAULT_UNCERTAIN.items():
        centre = INPUT_COLUMNS[name].default
        low, high = (centre - spec["half_width"], centre + spec["half_width"]) if "half_width" in spec else (spec["low"], spec["high"])
        rows[name] = rng.uniform(low, high, len(rows))
    labels = rows.pop("label").to_numpy()
    rows.index = [f"{label}/{k % replicates}" for k, label in enumerate(labels)]
    summary = floewarp.simulate(rows, device=device, event_capacity=0, progress=False).summary
    summary["condition"] = labels
    grouped = summary.groupby("condition")
    modal = grouped["regime"].agg(lambda r: r.fillna("failed").value_counts().idxmax())
    table = pd.DataFrame({"today_regime": modal.loc[observed.index], "paper_regime": observed["paper_regime"],
                          "held_out_regime": validation["held_out_regime"],
                          "today_f_col": grouped["f_col"].median().loc[observed.index],
                          "today_v_col": grouped["v_col_tracked_mean"].median().loc[observed.index]})
    table["today_regime_ok"] = table["today_regime"] == table["paper_regime"]
    regime_two = observed["paper_regime"] == "II"
    for name, low, high in (("f_col", "paper_f_col_min", "paper_f_col_max"), ("v_col", "paper_v_col_min", "paper_v_col_max")):
        centre = 0.5 * (observed[low] + observed[high])
        table[f"today_{name}_error"] = np.where(regime_two, table[f"today_{name}"] / centre - 1, np.nan)
        tolerance = paper.F_COL_TOLERANCE if name == "f_col" else paper.V_COL_TOLERANCE
        inside = paper.within_stated_range(table[f"today_{name}"], observed[low], observed[high], tolerance)
        table[f"today_{name}_in_range"] = pd.array(np.where(regime_two, inside, pd.NA), dtype="boolean")
    table.attrs["replicates"] = replicates
    return table


if __name__ == "__main__":
    main()
