"""Haskind's relation for a lone disk against the wall's panel count: is the residual the forces' or the check's?

``studies/pair_table.py`` checks each node's diffraction forces against Haskind's relation
(``pair_table.haskind_diffraction``: −ρ ∫ φ_j ∂φ_0/∂n dS at the panels' centres). On the refined
mesh the residual grew while the forces converged. This study solves a lone disk of the table's
draft (d/D 0.0225, h/D 2.08) at one kD on the table's mesh with 2, 4 and 8 wall panels and on the
refined mesh, and prints, per dof, Haskind's residual over the excitation and the diffraction
force itself: a residual that grows while the force stays put is the check's.

    python studies/haskind_wall.py               # kD 4.8, four meshes, about 20 s on one core
    python studies/haskind_wall.py --kd 3.0
    python studies/haskind_wall.py --quick       # two meshes
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

import pair_table
from disk_bodies import GRAVITY, MESH, REFINED_MESH, disk_body


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--kd", type=float, default=4.8)
    parser.add_argument("--quick", action="store_true", help="the table's mesh with 2 and 8 wall panels only")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/haskind_wall.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    depth = pair_table.DEPTH_OVER_DIAMETER
    omega = float(np.sqrt(GRAVITY * args.kd * np.tanh(args.kd * depth)))
    meshes = {"table's mesh (2 wall panels)": MESH, "table's, 8 wall panels": {**MESH, "wall_min": 8}}
    if not args.quick:
        meshes = {"table's mesh (2 wall panels)": MESH, "table's, 4 wall panels": {**MESH, "wall_min": 4},
                  "table's, 8 wall panels": {**MESH, "wall_min": 8}, "refined (4 wall panels)": REFINED_MESH}
    print(f"lone disk, d/D {pair_table.DRAFT}, h/D {depth}, kD {args.kd}: Haskind's residual |F_H - F_D| / |F_exc| "
          "and |F_D| per dof (surge, heave, pitch)")
    for name, mesh in meshes.items():
        started = time.perf_counter()
        lone, inertia, stiffness, _, _ = disk_body(pair_table.DRAFT, mesh, pair_table.DENSITY_RATIO)
        results, _dofs, _added, _damping, excitation, _motion = pair_table.solve(lone, inertia, stiffness, omega, depth)
        haskind, diffraction = pair_table.haskind_diffraction(results), pair_table.diffraction_forces(results)
        residual = np.abs(haskind - diffraction) / np.abs(excitation)
        print(f"  {name:30s} residual {np.array2string(residual, precision=4)}, |F_D| "
              f"{np.array2string(np.abs(diffraction), precision=2)}  ({time.perf_counter() - started:.0f} s)", flush=True)


if __name__ == "__main__":
    main()
