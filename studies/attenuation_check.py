"""The coupled attenuation solve against what it must reproduce: held floes under quadratic drag
(the analytic a(x) = 1 / (α x + 1/a0) of Herman et al. 2019, ``drag_only_profile``) from a
chain that takes 86 % of the wave energy flux to one that takes 99 % of it, and a colliding lab chain whose
energy books must close.

For each held chain: the largest relative amplitude error along the chain, the transmitted
amplitude against the analytic one, the runs, whether any were averaged, and the closure. For
the colliding chain: runs, closure (against the integrator's own energy residual), transmission
and α at the peak with its standard error.

    python studies/attenuation_check.py            # c_d = 0.5, 1.5, 3 and the lab chain (about 20 s)
    python studies/attenuation_check.py --quick    # c_d = 0.5 and 3 only
"""

from __future__ import annotations

import argparse
import sys

import numpy as np
import pandas as pd

from floewarp.attenuation import attenuate, drag_only_profile

AMPLITUDE, FREQUENCY, DEPTH, DIAMETER, CONCENTRATION = 0.02, 1.0, 0.83, 0.4, 0.8


def held(c_d: float) -> dict:
    chains = pd.DataFrame({"floe_count": [40], "boundary": "open", "held": 1, "frequency": FREQUENCY,
                           "amplitude": AMPLITUDE, "c_d": c_d, "concentration": CONCENTRATION, "t_s": 0.0}, index=["held"])
    result = attenuate(chains, periods=10, average_periods=8, replicates=1, tolerance=0.005, max_iterations=30)
    profile = result.profile
    exact, _ = drag_only_profile(profile["x"], AMPLITUDE, FREQUENCY, DEPTH, DIAMETER, CONCENTRATION, c_d)
    summary = result.summary.iloc[0]
    return {"c_d": c_d, "flux_taken": 1 - summary["transmission"],
            "largest_error": float(np.max(np.abs(profile["amplitude"] / exact - 1))),
            "end_amplitude": float(profile["amplitude"].iloc[-1] / AMPLITUDE), "end_exact": float(exact[-1] / AMPLITUDE),
            "runs": int(summary["iterations"]), "averaged": int(result.history["averaged"].max()),
            "converged": bool(summary["converged"]), "energy_closure": float(summary["energy_closure"])}


def colliding() -> dict:
    chains = pd.DataFrame({"frequency": 0.8, "amplitude": 0.02, "floe_count": 60, "boundary": "open", "concentration": 0.9,
                           "restitution": 0.5, "c_d": 0.01, "t_s": 0.0, "diameter_spread": 0.2}, index=["lab"])
    result = attenuate(chains, periods=40, average_periods=30, floes_per_bin=6, replicates=4)
    summary = result.summary.iloc[0]
    out = {"runs": int(summary["iterations"]), "converged": bool(summary["converged"]), "status": summary["status"]}
    out.update({name: float(summary[name]) for name in ("energy_closure", "energy_residual", "transmission", "alpha_peak",
                                                         "alpha_peak_stderr", "dissipation_collisions", "dissipation_drag")})
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="two held chains, no colliding chain")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/attenuation_check.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    rows = [held(c_d) for c_d in ((0.5, 3.0) if args.quick else (0.5, 1.5, 3.0))]
    print(pd.DataFrame(rows).to_string(index=False, float_format="%.4g"))
    if not args.quick:
        print("colliding lab chain: " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                                 for k, v in colliding().items()))


if __name__ == "__main__":
    main()
