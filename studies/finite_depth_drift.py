"""A lone disk's mean drift in water that is not deep for the wave: the control surface against the
far field, on two cylinders, with each of capytaine's finite-depth Green functions (issue 28 §1).

The pair table's drift checks (``tests/test_pair_table.py``) compare each node's control-surface
drift (``pair_table.control_surface_drift``: the momentum flux through a vertical cylinder) with
the far-field (Maruo) drift. On the lab's h/D 2.08 they agreed within 0.6 % at every kD above the
integral's floor; on h/D 0.6, with capytaine 3.0.0's ``far_field_mean_drift_force``, the control
surface ran above the far field by 7.8 % at kD 3.0 (kh 1.8), less as kh grew. The cause is that
formula's finite-depth constants, not the field: with those of ``disk_bodies.maruo_coefficients``
(derived there from the finite-depth Green function's far field) the far field meets the control
surfaces, and the optical theorem (``energy_balance``), which checks the constants without the
drift, balances within a fraction of a per cent where capytaine's leaves 5 %. The drift inside a
control surface does not depend on where the surface runs, so this study solves the lone disk
once (a second or two) and sets beside each other both far fields, the energy balance and the
flux through cylinders of radius 0.75 D (the nodes') and 1.5 D, with:

- ``delhommeau``: capytaine's default Green function (Delhommeau's, its finite-depth part a Prony
  fit in Python), as the table's nodes were solved;
- ``fortran-prony``: the same with Nemoh's Fortran Prony fit;
- ``legacy``: its legacy finite-depth method;
- ``fingreen``: FinGreen3D (Liu et al.'s series expansions).

    python studies/finite_depth_drift.py                    # kD 3.0 on h/D 0.6 and on h/D 2.08; about 4 min on one core
    python studies/finite_depth_drift.py --kd 2.3 3.0 3.6 4.2 --depth 0.6 2.08 --green delhommeau
    python studies/finite_depth_drift.py --quick            # kD 3.0 on h/D 0.6, delhommeau only
    python studies/finite_depth_drift.py --refined --green delhommeau   # the refined mesh, about 2 min a depth

Drifts in ρ g a² D; the disk is the table's (d/D 0.0225, its mesh, or ``--refined``).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

sys.path.insert(0, str(Path(__file__).resolve().parent))
import pair_table  # noqa: E402  (the solve and the two drift integrals)
from disk_bodies import MESH, REFINED_MESH, THETA, disk_body, maruo_coefficients, maruo_terms  # noqa: E402

GREEN_FUNCTIONS = ("delhommeau", "fortran-prony", "legacy", "fingreen")
RADII = (0.75, 1.5)


def green_function(name: str):
    """capytaine's Green function of that name (GREEN_FUNCTIONS)."""
    import capytaine as cpt  # the [hydro] extra: this study only

    return {"delhommeau": cpt.Delhommeau, "fingreen": cpt.FinGreen3D,
            "fortran-prony": lambda: cpt.Delhommeau(finite_depth_prony_decomposition_method="fortran"),
            "legacy": lambda: cpt.Delhommeau(finite_depth_method="legacy")}[name]()


def capytaine_far_field_drift(results, dofs, motion) -> float:
    """The lone disk's far-field drift [N per m² of wave amplitude] from capytaine 3.0.0's own
    ``far_field_mean_drift_force`` (the nodes solved before 2026-12-24 carry it)."""
    from capytaine.post_pro.kochin import compute_kochin  # the [hydro] extra: this study only
    from capytaine.post_pro.mean_drift_force import far_field_mean_drift_force  # the [hydro] extra

    omega = results[0].omega
    dataset = xr.Dataset(coords={"omega": [omega], "wave_direction": [0.0], "radiating_dof": dofs, "theta": THETA})
    dataset["kochin_diffraction"] = (("omega", "wave_direction", "theta"), [[compute_kochin(results[0], THETA)]])
    dataset["kochin_radiation"] = (("omega", "radiating_dof", "theta"), [[compute_kochin(r, THETA) for r in results[1:]]])
    for name in ("wavenumber", "water_depth", "rho", "g"):
        dataset[name] = getattr(results[0], name)
    response = xr.DataArray(motion.reshape(1, 1, -1), dims=("omega", "wave_direction", "radiating_dof"),
                            coords={"omega": [omega], "wave_direction": [0.0], "radiating_dof": dofs})
    force = far_field_mean_drift_force(response, dataset)["drift_force_surge"]
    return float(np.real(np.asarray(force.values).ravel()[0]))


def energy_balance(results, motion) -> float:
    """The optical theorem with ``maruo_coefficients``' constants, a check of them independent of
    the drift: for a freely floating disk that loses no energy the waves it scatters carry away
    what their interference with the incident wave takes from it, c₁ (−Im H̃(0)) = c₂ ∫ |H̃|² dθ (the
    drift's two terms with cos → 1). Returns the residual, 1 − c₂ ∫ |H̃|² / (−c₁ Im H̃(0)) [-]
    (2.1 % in deep water at kD 3.0, the BEM's own imbalance)."""
    first = results[0]
    c1, c2 = maruo_coefficients(first.omega, first.wavenumber, first.water_depth, first.rho)
    forward, scattered = maruo_terms(pair_table.total_kochin(results, motion), THETA, np.ones_like)
    return float(1.0 - c2 * scattered / (-c1 * forward))


def lone_drifts(kd: float, depth: float, name: str, mesh: dict = MESH) -> dict:
    """The lone disk at kD on h/D ``depth`` with Green function ``name`` on ``mesh``: its far-field
    drift and its control-surface drift through each of RADII [ρ g a² D], its surge excitation
    [ρ g a D²]."""
    import capytaine as cpt  # the [hydro] extra: this study only

    lone, inertia, stiffness, _, _ = disk_body(pair_table.DRAFT, mesh, pair_table.DENSITY_RATIO)
    omega = float(np.sqrt(pair_table.GRAVITY * kd * np.tanh(kd * depth)))
    solver = cpt.BEMSolver(green_function=green_function(name))
    started = time.perf_counter()
    results, dofs, _, _, excitation, motion = pair_table.solve(lone, inertia, stiffness, omega, depth, solver)
    scale = pair_table.WATER_DENSITY * pair_table.GRAVITY
    row = {"green function": name, "mesh": "refined" if mesh is REFINED_MESH else "table's", "kD": kd,
           "h/D": depth, "kh": kd * depth,
           "surge excitation": abs(excitation[0]) / scale,
           "far field, capytaine's": capytaine_far_field_drift(results, dofs, motion) / scale,
           "far field": pair_table.far_field_drift(results, motion) / scale}
    row["energy balance"] = energy_balance(results, motion)
    for radius in RADII:
        row[f"cylinder {radius:g} D"] = pair_table.control_surface_drift(results, motion, 0.0, radius,
                                                                         solver=solver) / scale
    row["near / far - 1"] = row[f"cylinder {RADII[0]:g} D"] / row["far field"] - 1
    row["near / capytaine's - 1"] = row[f"cylinder {RADII[0]:g} D"] / row["far field, capytaine's"] - 1
    row["s"] = time.perf_counter() - started
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kd", type=float, nargs="+", default=[3.0], help="kD (default: 3.0)")
    parser.add_argument("--depth", type=float, nargs="+", default=[0.6, 2.08], help="h/D (default: 0.6 2.08)")
    parser.add_argument("--green", nargs="+", choices=GREEN_FUNCTIONS, default=list(GREEN_FUNCTIONS))
    parser.add_argument("--refined", action="store_true", help="the refined mesh (disk_bodies.REFINED_MESH)")
    parser.add_argument("--quick", action="store_true", help="h/D 0.6, delhommeau only")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/finite_depth_drift.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    depths, greens = ([0.6], ["delhommeau"]) if args.quick else (args.depth, args.green)
    mesh = REFINED_MESH if args.refined else MESH
    rows = [lone_drifts(kd, depth, name, mesh) for kd in args.kd for depth in depths
            for name in (greens if depth < pair_table.DEPTH_OVER_DIAMETER else ["delhommeau"])]
    with pd.option_context("display.width", 200, "display.max_columns", 20):
        print(pd.DataFrame(rows).to_string(index=False, float_format="%.4g"))


if __name__ == "__main__":
    main()
