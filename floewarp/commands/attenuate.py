"""``floewarp attenuate``: wave attenuation from an open chain of floes (coupled energy balance)."""

from __future__ import annotations

import pandas as pd

from ..attenuation import alpha_resolved, attenuate, floe_layout, write_attenuation
from ..tables import remove_if_empty
from . import say
from .reporting import prepare_out, running_on


def run(args) -> int:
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
    out = prepare_out(args.out)
    running_on(args.device)
    try:
        result = attenuate(chains, floes, args.device, periods=args.periods, average_periods=args.average_periods,
                           floes_per_bin=args.floes_per_bin, replicates=args.replicates, tolerance=args.tolerance,
                           max_iterations=args.max_iterations, progress=say)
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
