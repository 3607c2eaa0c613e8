"""The potential flow of two floating disks in line with the wave (issue 28 §1), computed with capytaine.

Two equal free-floating disks of unit diameter, the back one (up-wave, disk 1) at x = 0 and the
front one (down-wave, disk 2) at x = 1 + s/D, in waves travelling along +x, solved as one
capytaine problem (a Multibody of six degrees of freedom: each disk's surge, heave and pitch).
Each node (kD, s/D, kh, d/D) keeps:

- each disk's complex excitation (surge, heave, pitch), referred to the incident elevation at
  its own centre (so that a disk alone, or far from the other, has the lone disk's);
- the 6 × 6 added mass and radiation damping, with the cross-disk terms;
- the free pair's motions (RAOs: both disks free, no moorings, as the lone table's RAOs);
- **each disk's own mean drift force**, from the momentum flux through a vertical cylinder around
  that disk alone (a control surface, from the free surface to the bed, of radius R + s/2 so that
  it passes midway through the gap), and the pair's total from capytaine's far field (Maruo);
- the same for the lone disk at the same (kD, kh, d/D), solved beside it.

Why a control surface and not a pressure integration over each hull (near field, Pinkster):
capytaine's velocity on the hull itself is not usable (on this mesh its normal component
misses the radiation condition by 50 %, and at 2 mm off the hull by 21 %: the thin wall's
panels and the sharp corner), while off the body the field is smooth and the control-surface
drift of a lone disk equals the far-field drift within 0.4 % (kD 4 and 6, d/D 0.0225, kh 3).
The control surface needs the velocity and elevation only on it, and no body motion terms.

The checks recorded per node: the two disks' drifts summed against the pair's far-field drift,
the lone disk's control-surface drift against its far-field drift, and each disk's drift through
a second cylinder a quarter of the gap from its edge (the drift does not depend on where the
surface runs, so the change measures how well the field in the gap is resolved):
``drift_sum_error``, ``lone_drift_error``, ``control_surface_change``. The pair is solved with its mirror symmetry across y = 0
(``disk_bodies.mirrored_body``: the same panels, two half-size BEM systems; the node's
``symmetry`` attribute says so; the nodes of s/D ≤ 0.8 were solved without it, and
``--mirror-check`` measures the saving and the agreement). Each node is written to its own NetCDF file in ``--nodes`` as it is
solved; a rerun skips the nodes already there (same mesh and capytaine version), so the table
can be built over several runs, on any number of machines; ``--assemble`` merges them into the
table (CF-style NetCDF).

    pip install ".[hydro]"
    python studies/pair_table.py --quick                   # 2 kD x 2 s/D on a coarse mesh, ~5 min on 2 cores
    python studies/pair_table.py                           # the table's nodes, resuming; ~1-2 min a node
    python studies/pair_table.py --assemble                # the (d/D, h/D) slices' nodes -> floewarp/data/pair_table.nc
    python studies/pair_table.py --kd 4.0 --gap 0.05       # one node
    python studies/pair_table.py --report                  # the solved nodes as a table
    python studies/pair_table.py --workers 16 --time-budget 540   # a 16-core host, whole nodes by 9 min
    python studies/pair_table.py --mirror-check --kd 4.2 --gap 0.2 --quick   # the y-mirror's saving and agreement
    python studies/pair_table.py --refresh-far-field --pair --workers 2 --draft 0.06   # a slice's far-field drifts

Conventions as studies/hydrodynamic_table.py: complex amplitudes q(t) = Re[q e^{-iωt}], incident
elevation Re[a e^{i(kx - ωt)}]; dimensionless forms likewise (excitation / (ρ g a D²), drift /
(ρ g a² D), added mass / (ρ D³), damping / (ρ ω D³), with D⁴, D⁵ for the pitch couplings).
"""

from __future__ import annotations

import argparse
import ast
import concurrent.futures
import datetime
import itertools
import multiprocessing
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr
from disk_bodies import (DOFS, GRAVITY, MESH, REFINED_MESH, THETA, WATER_DENSITY, disk_body, maruo_surge_drift,
                         mirrored_body)

ROOT = Path(__file__).resolve().parents[1]
#: The table's axes: kD over the lab's and the barrier-free campaign's waves (λ/D 12.6-1.05), the
#: gap from nearly touching to beyond a wavelength (and s/D 6.4, solved with ``--gap 6.4``), two
#: depths, the lab's (h/D 2.08; deep water above kD ≈ 1.5) and shallow water (h/D 0.6, kh = 0.3-3.6
#: over the kD nodes), and two drafts: the lab disks' (DRAFT, whose nodes on the lab's depth are
#: in the main folder) and thick floes' (each other draft or depth a folder of its own).
KD_NODES = np.array([0.5, 1.0, 1.6, 2.3, 3.0, 3.6, 4.2, 4.8, 5.4, 6.0])
GAP_NODES = np.array([0.02, 0.05, 0.1, 0.2, 0.4, 0.8, 1.6, 3.2])
DEPTH_OVER_DIAMETER = 2.08
DRAFT = 0.0225
THICK_DRAFT = 0.06
SHALLOW_DEPTH_OVER_DIAMETER = 0.6
#: The slices (d/D, h/D) the shipped table assembles: both drafts on both depths (a slice no
#: folder holds would be NaN in the file, and floewarp.pair_hydrodynamics would fill it on reading).
TABLE_SLICES = ((DRAFT, DEPTH_OVER_DIAMETER), (THICK_DRAFT, DEPTH_OVER_DIAMETER), (DRAFT, SHALLOW_DEPTH_OVER_DIAMETER),
                (THICK_DRAFT, SHALLOW_DEPTH_OVER_DIAMETER))
QUICK = dict(kd=np.array([2.3, 4.2]), gap=np.array([0.05, 0.8]),
             mesh={"radial": 10, "around": 40, "wall_per_D": 40, "wall_min": 2})
DENSITY_RATIO = 0.636
NAMES = ("back", "front")
#: Points of the control cylinder: around its half y ≥ 0 (the x-z plane is a mirror plane) and down
#: to the bed (Gauss-Legendre in s, z = -h s², dense near the surface).
CONTROL_POINTS = {"around": 96, "down": 48}


def pair_bodies(gap: float, mesh: dict, draft: float = DRAFT, mirror: bool = True):
    """The two disks (back at x = 0, front at x = 1 + gap) as one capytaine Multibody, the lone disk,
    and one disk's inertia and hydrostatic stiffness (3 × 3: surge, heave, pitch). ``mirror``: the
    pair's meshes keep its mirror symmetry across y = 0 (``disk_bodies.mirrored_body``; the lone
    disk keeps its rotation symmetry either way)."""
    import capytaine as cpt  # the [hydro] extra: this study only

    lone, inertia, stiffness, _, _ = disk_body(draft, mesh, DENSITY_RATIO)
    one = mirrored_body(lone) if mirror else lone
    back = one.copy(name=NAMES[0])
    front = one.translated_x(1.0 + gap, name=NAMES[1])
    return cpt.FloatingBody.join_bodies(back, front, name="pair"), lone, inertia, stiffness


def solve(body, inertia, stiffness, omega: float, depth: float, solver=None):
    """Diffraction and radiation of ``body`` (any number of disks): the results (sources kept), the
    dataset of coefficients, the dof names and the free motions ξ (per unit wave amplitude).
    ``solver``: a capytaine BEMSolver (default: capytaine's default, as the table's nodes)."""
    import capytaine as cpt  # the [hydro] extra: this study only

    problems = [cpt.DiffractionProblem(body=body, wave_direction=0.0, omega=omega, water_depth=depth,
                                       rho=WATER_DENSITY, g=GRAVITY)]
    problems += [cpt.RadiationProblem(body=body, radiating_dof=dof, omega=omega, water_depth=depth,
                                      rho=WATER_DENSITY, g=GRAVITY) for dof in body.dofs]
    results = (solver or cpt.BEMSolver()).solve_all(problems, keep_details=True, progress_bar=False)
    data = cpt.assemble_dataset(results, hydrostatics=False)
    dofs = list(body.dofs)
    count = len(dofs) // 3
    mass = np.kron(np.eye(count), inertia)
    spring = np.kron(np.eye(count), stiffness)
    added = data.added_mass.sel(influenced_dof=dofs, radiating_dof=dofs).values.reshape(len(dofs), len(dofs))
    damping = data.radiation_damping.sel(influenced_dof=dofs, radiating_dof=dofs).values.reshape(len(dofs), len(dofs))
    excitation = data.excitation_force.sel(influenced_dof=dofs).values.reshape(len(dofs))
    motion = np.linalg.solve(-omega**2 * (mass + added) - 1j * omega * damping + spring, excitation)
    return results, dofs, added, damping, excitation, motion


def far_field_drift(results, motion) -> float:
    """Mean surge drift [N per m² of wave amplitude] of everything in the problem: the far field
    (Maruo) with capytaine's Kochin functions of the diffraction and of the free motions, and the
    finite-depth constants of ``disk_bodies.maruo_coefficients`` (capytaine 3.0.0's own formula is
    off in water that is not deep for the wave; nodes solved before 2026-12-24 carry it, their
    ``far_field_formula`` attribute absent)."""
    first = results[0]
    return maruo_surge_drift(total_kochin(results, motion), THETA, first.omega, first.wavenumber, first.water_depth,
                             first.rho)


def total_kochin(results, motion) -> np.ndarray:
    """capytaine's Kochin function of the total scattered field at the angles THETA: diffraction
    plus Σ ξ_k × radiation k (as ``total_sources``)."""
    from capytaine.post_pro.kochin import compute_kochin  # the [hydro] extra: this study only

    return compute_kochin(results[0], THETA) + sum(x * compute_kochin(r, THETA) for x, r in zip(motion, results[1:]))


def haskind_diffraction(results) -> np.ndarray:
    """Each dof's diffraction force from its radiation solution alone (Haskind's relation), the
    independent check of the diffraction problem's forces.

    With capytaine's conventions (normals out of the hull, ∂φ_j/∂n = −iω n·d_j on the hull, the
    diffraction potential's ∂φ_D/∂n = −∂φ_0/∂n, p = iωρφ, F_j = −∫ p n·d_j dS), Green's second
    identity turns F_D,j = −iωρ ∫ φ_D n·d_j dS into −ρ ∫ φ_j ∂φ_0/∂n dS, over every hull in the
    problem: for a pair, disk 1's forces come from its radiation in the other disk's presence.
    """
    from capytaine.bem.airy_waves import airy_waves_velocity  # the [hydro] extra: this study only

    diffraction = results[0].problem
    mesh = diffraction.body.mesh
    incident_normal_velocity = np.sum(airy_waves_velocity(mesh.faces_centers, diffraction) * mesh.faces_normals, axis=1)
    hull = diffraction.body.hull_mask
    return np.array([-diffraction.rho * np.sum(r.potential[hull] * incident_normal_velocity * mesh.faces_areas)
                     for r in results[1:]])


def diffraction_forces(results) -> np.ndarray:
    """The diffraction problem's forces on each dof, in the order of the radiation problems."""
    return np.array([results[0].forces[r.radiating_dof] for r in results[1:]])


def total_sources(results, motion) -> np.ndarray:
    """The source strengths of the total scattered field: diffraction plus Σ ξ_k × radiation k."""
    return results[0].sources + sum(x * r.sources for x, r in zip(motion, results[1:]))


def control_surface_drift(results, motion, centre_x: float, radius: float, chunk: int = 2000,
                          solver=None) -> float:
    """Mean surge drift [N per m² of wave amplitude] on whatever lies inside the vertical cylinder of
    ``radius`` about (centre_x, 0), from the free surface to the bed: minus the mean momentum flux
    out through it, F = −∬ [−¼ρ|∇φ|² n_x + ½ρ Re(u_x conj(u_n))] dS − ¼ρg ∮ |ζ|² n_x dl (n out of
    the cylinder; complex amplitudes of the total first-order field, incident + diffracted +
    radiated by the free motions). ``solver``: the BEMSolver whose Green function evaluates the
    field (the one that solved ``results``; default: capytaine's default)."""
    import capytaine as cpt  # the [hydro] extra: this study only
    from capytaine.bem.airy_waves import (  # the [hydro] extra
        airy_waves_free_surface_elevation,
        airy_waves_velocity,
    )

    problem, omega, depth = results[0].problem, results[0].omega, results[0].water_depth
    sources = total_sources(results, motion)
    mesh = results[0].body.mesh_including_lid
    engine = (solver or cpt.BEMSolver()).engine
    gf = dict(free_surface=results[0].free_surface, water_depth=depth, wavenumber=results[0].encounter_wavenumber)
    around, down = CONTROL_POINTS["around"], CONTROL_POINTS["down"]
    theta = (np.arange(around) + 0.5) * np.pi / around
    s, w = np.polynomial.legendre.leggauss(down)
    s, w = 0.5 * (s + 1), 0.5 * w
    z, dz = -depth * s**2, depth * 2 * s * w
    angle, height = np.meshgrid(theta, z, indexing="ij")
    weight = np.outer(np.full(around, np.pi / around), dz).ravel() * radius
    points = np.stack([centre_x + radius * np.cos(angle).ravel(), radius * np.sin(angle).ravel(), height.ravel()], axis=1)
    normal = np.stack([np.cos(angle).ravel(), np.sin(angle).ravel(), np.zeros(angle.size)], axis=1)
    flux = 0.0
    for start in range(0, len(points), chunk):
        part = points[start:start + chunk]
        gradient = engine.build_fullK_matrix(part, mesh, **gf)
        velocity = airy_waves_velocity(part, problem) + np.stack([g @ sources for g in gradient], axis=-1)
        normal_velocity = np.sum(velocity * normal[start:start + chunk], axis=1)
        integrand = (-0.25 * WATER_DENSITY * np.sum(np.abs(velocity)**2, axis=1) * normal[start:start + chunk, 0]
                     + 0.5 * WATER_DENSITY * np.real(velocity[:, 0] * np.conj(normal_velocity)))
        flux += np.sum(integrand * weight[start:start + chunk])
    waterline = np.stack([centre_x + radius * np.cos(theta), radius * np.sin(theta), np.zeros(around)], axis=1)
    scattered = engine.build_S_matrix(waterline, mesh, **gf) @ sources
    elevation = airy_waves_free_surface_elevation(waterline, problem) + 1j * omega / GRAVITY * scattered
    line = -0.25 * WATER_DENSITY * GRAVITY * np.sum(np.abs(elevation)**2 * np.cos(theta)) * radius * np.pi / around
    return 2.0 * (-flux + line)  # both halves of the cylinder


def solve_node(kd: float, gap: float, mesh: dict, draft: float = DRAFT, mirror: bool = True,
               depth: float = DEPTH_OVER_DIAMETER) -> xr.Dataset:
    """One node: the pair and the lone disk at kD, s/D, kh = depth kD (depth h/D), d/D = draft;
    dimensionless. ``mirror``: solve the pair with its y-mirror symmetry (``pair_bodies``)."""
    started = time.perf_counter()
    wavenumber = kd
    omega = float(np.sqrt(GRAVITY * wavenumber * np.tanh(wavenumber * depth)))
    pair, lone, inertia, stiffness = pair_bodies(gap, mesh, draft, mirror)
    results, _, added, damping, excitation, motion = solve(pair, inertia, stiffness, omega, depth)
    lone_results, _, lone_added, lone_damping, lone_excitation, lone_motion = solve(
        lone, inertia, stiffness, omega, depth)
    # The drift inside a control surface does not depend on where it runs (only the body inside
    # matters): each disk's drift through a cylinder midway through the gap, and through one a
    # quarter of the gap from its edge, tell how well the field near the gap is resolved.
    centres = (0.0, 1.0 + gap)
    drift = np.array([control_surface_drift(results, motion, centre, 0.5 + 0.5 * gap) for centre in centres])
    inner = np.array([control_surface_drift(results, motion, centre, 0.5 + 0.25 * gap) for centre in centres])
    pair_far = far_field_drift(results, motion)
    lone_near = control_surface_drift(lone_results, lone_motion, 0.0, 0.75)
    lone_far = far_field_drift(lone_results, lone_motion)
    haskind, lone_haskind = haskind_diffraction(results), haskind_diffraction(lone_results)
    diffraction, lone_diffraction = diffraction_forces(results), diffraction_forces(lone_results)
    rho, g = WATER_DENSITY, GRAVITY
    # Each disk's excitation referred to the incident elevation at its own centre (the front's is
    # e^{ik(1 + gap)} at the pair's origin).
    # D = 1, so the forms of the module docstring reduce to these scales.
    shift = np.repeat([1.0, np.exp(-1j * wavenumber * (1.0 + gap))], 3)
    pair_dims, matrix_dims = ("body", "dof"), ("body", "dof", "other_body", "other_dof")
    node = xr.Dataset(
        {
            "excitation": (pair_dims, (excitation * shift / (rho * g)).reshape(2, 3)),
            "motion": (pair_dims, (motion * shift).reshape(2, 3)),
            "added_mass": (matrix_dims, (added / rho).reshape(2, 3, 2, 3)),
            "radiation_damping": (matrix_dims, (damping / (rho * omega)).reshape(2, 3, 2, 3)),
            "drift_force": (("body",), drift / (rho * g)),
            "drift_force_inner_surface": (("body",), inner / (rho * g)),
            "pair_far_field_drift": ((), pair_far / (rho * g)),
            "diffraction_force": (pair_dims, (diffraction * shift / (rho * g)).reshape(2, 3)),
            "haskind_diffraction_force": (pair_dims, (haskind * shift / (rho * g)).reshape(2, 3)),
            "lone_excitation": (("dof",), lone_excitation / (rho * g)),
            "lone_diffraction_force": (("dof",), lone_diffraction / (rho * g)),
            "lone_haskind_diffraction_force": (("dof",), lone_haskind / (rho * g)),
            "lone_motion": (("dof",), lone_motion),
            "lone_added_mass": (("dof", "other_dof"), lone_added / rho),
            "lone_radiation_damping": (("dof", "other_dof"), lone_damping / (rho * omega)),
            "lone_drift_force": ((), lone_near / (rho * g)),
            "lone_far_field_drift": ((), lone_far / (rho * g)),
        },
        coords={"body": list(NAMES), "dof": list(DOFS), "other_body": list(NAMES), "other_dof": list(DOFS)},
    ).expand_dims(kD=[kd], gap_over_diameter=[gap])
    node.attrs.update(omega=omega, depth_over_diameter=depth, draft_over_diameter=draft,
                      mesh=repr(mesh), symmetry="y-mirror" if mirror else "none", far_field_formula=FAR_FIELD_FORMULA,
                      elapsed_s=round(time.perf_counter() - started, 1))
    return node


#: The table's nodes: those of the lab disks (DRAFT) on the table's depth and mesh here, every
#: other draft, depth or mesh in a folder of its own beside them (``node_folder``).
TABLE_FOLDER = ROOT / "studies" / "pair_table_nodes"


def node_folder(draft: float = DRAFT, depth: float = DEPTH_OVER_DIAMETER, refined: bool = False) -> Path:
    """The folder of the nodes of disks of d/D ``draft`` on h/D ``depth`` (on the refined mesh)."""
    if (draft, depth, refined) == (DRAFT, DEPTH_OVER_DIAMETER, False):
        return TABLE_FOLDER
    return TABLE_FOLDER / f"d{draft:g}_h{depth:g}{'_refined' if refined else ''}"


def node_path(folder: Path, kd: float, gap: float) -> Path:
    return folder / f"kD{kd:.3f}_gap{gap:.3f}.nc"


def complex_to_parts(dataset: xr.Dataset) -> xr.Dataset:
    """NetCDF has no complex numbers: each complex variable as NAME_real and NAME_imag."""
    out = xr.Dataset(coords=dataset.coords, attrs=dataset.attrs)
    for name, variable in dataset.data_vars.items():
        if np.iscomplexobj(variable.values):
            out[f"{name}_real"] = variable.real
            out[f"{name}_imag"] = variable.imag
        else:
            out[name] = variable
    return out


def parts_to_complex(dataset: xr.Dataset) -> xr.Dataset:
    out = xr.Dataset(coords=dataset.coords, attrs=dataset.attrs)
    for name in dataset.data_vars:
        if name.endswith("_imag"):
            continue
        if name.endswith("_real"):
            base = name[:-5]
            out[base] = dataset[name] + 1j * dataset[f"{base}_imag"]
        else:
            out[name] = dataset[name]
    return out


def node_row(node: xr.Dataset) -> dict:
    """One solved node (its kD and s/D dimensions dropped) in numbers: each disk's surge excitation
    over the lone disk's, the drifts [ρ g a² D] and the checks."""
    lone = abs(complex(node["lone_excitation"].sel(dof="Surge")))
    drift = {name: float(node["drift_force"].sel(body=name)) for name in NAMES}
    inner = {name: float(node["drift_force_inner_surface"].sel(body=name)) for name in NAMES}
    far = float(node["pair_far_field_drift"])
    return {"kD": float(node.kD), "lambda_over_D": 2 * np.pi / float(node.kD), "s_over_D": float(node.gap_over_diameter),
            **{f"F1_{name}/lone": abs(complex(node["excitation"].sel(body=name, dof="Surge"))) / lone for name in NAMES},
            **{f"drift_{name}": drift[name] for name in NAMES}, **{f"inner_{name}": inner[name] for name in NAMES},
            "drift_lone": float(node["lone_drift_force"]), "far_lone": float(node["lone_far_field_drift"]),
            "far_pair": far, "front-back": drift["front"] - drift["back"],
            "sum_vs_far": (sum(drift.values()) - far) / max(abs(far), 1e-6),
            "surface_change": max(abs(inner[n] - drift[n]) for n in NAMES) / max(max(abs(v) for v in drift.values()), 1e-6),
            "haskind": float((abs(node["haskind_diffraction_force"] - node["diffraction_force"]) / abs(node["excitation"])).max())
            if "haskind_diffraction_force" in node else np.nan}


def summary_line(node: xr.Dataset) -> str:
    """One node's drifts and surge excitations against the lone disk's, and its checks, in words."""
    row = node_row(node)
    return (f"drift back {row['drift_back']:+.5f} ({row['inner_back']:+.5f} on the inner surface), front "
            f"{row['drift_front']:+.5f} ({row['inner_front']:+.5f}) (sum {row['drift_back'] + row['drift_front']:+.5f} "
            f"against the far field's {row['far_pair']:+.5f}; lone {row['drift_lone']:+.5f}, far field "
            f"{row['far_lone']:+.5f}); surge excitation over the lone disk's: back {row['F1_back/lone']:.3f}, "
            f"front {row['F1_front/lone']:.3f}")


def write_node(node: xr.Dataset, folder: Path) -> Path:
    """One solved node to its file, whole or not at all (written aside, then renamed)."""
    path = node_path(folder, float(node.kD[0]), float(node.gap_over_diameter[0]))
    temporary = path.with_suffix(".tmp")
    complex_to_parts(node).to_netcdf(temporary, engine="h5netcdf")
    temporary.replace(path)
    return path


#: The longest node this process has solved, s: a worker starts no node it cannot finish in time.
_longest_node_s = 0.0


def solve_and_write(kd: float, gap: float, mesh: dict, folder: Path, finish_by: float, draft: float = DRAFT,
                    depth: float = DEPTH_OVER_DIAMETER) -> str | None:
    """Solve and write one node, unless it would end after ``finish_by`` (time.time(), s); the log line."""
    global _longest_node_s
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    if time.time() + _longest_node_s > finish_by:
        return None
    node = solve_node(kd, gap, mesh, draft=draft, depth=depth)
    node.attrs["capytaine_version"] = cpt.__version__
    import scipy  # noqa: PLC0415  (the solve's LAPACK: two machines' nodes agree to 5e-4, not round-off)

    node.attrs["solved_on"] = (f"{platform.node()} ({os.cpu_count()} cores; Python {platform.python_version()}, "
                               f"numpy {np.__version__}, scipy {scipy.__version__})")
    write_node(node, folder)
    _longest_node_s = max(_longest_node_s, node.attrs["elapsed_s"])
    return (f"kD {kd:.2f} s/D {gap:.3f}: {summary_line(node.isel(kD=0, gap_over_diameter=0))}; "
            f"{node.attrs['elapsed_s']:.0f} s")


#: What a node's ``far_field_formula`` attribute says of its far-field drifts: nodes written
#: before 2026-12-24 lack it (both drifts by capytaine 3.0.0's finite-depth constants).
FAR_FIELD_FORMULA = "disk_bodies.maruo_coefficients"
LONE_FAR_FIELD_REFRESHED = "lone: disk_bodies.maruo_coefficients (refreshed 2026-12-24); pair: capytaine 3.0.0's"


def refresh_node(path: Path, pair: bool = False) -> str:
    """Write, into the node at ``path``, the lone disk's far-field drift with the finite-depth
    constants of ``disk_bodies.maruo_coefficients`` (the lone disk solved again at the node's kD,
    draft, depth and mesh: a second or two; kept where the node already has it), and with ``pair``
    the pair's too (the pair solved again for its far field alone: 12-50 s a node on 2026-12-24's
    2-core machine, recorded in the ``far_field_solved_on`` attribute). Nothing else in the node
    moves, so the table's interaction keeps its bits. The log line."""
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    started = time.time()
    with xr.open_dataset(path, engine="h5netcdf") as stored:
        node = stored.load()
    mesh = ast.literal_eval(node.attrs["mesh"])
    kd, gap = float(node.kD[0]), float(node.gap_over_diameter[0])
    draft, depth, omega = (float(node.attrs[key]) for key in ("draft_over_diameter", "depth_over_diameter", "omega"))
    if node.attrs.get("far_field_formula") in (FAR_FIELD_FORMULA, LONE_FAR_FIELD_REFRESHED):
        # Already of these constants: kept (solving it again moves it by LAPACK's last digits only).
        lone_far = float(node["lone_far_field_drift"].values.ravel()[0])
    else:
        lone, inertia, stiffness, _, _ = disk_body(draft, mesh, DENSITY_RATIO)
        results, *_, motion = solve(lone, inertia, stiffness, omega, depth)
        lone_far = far_field_drift(results, motion) / (WATER_DENSITY * GRAVITY)
        node["lone_far_field_drift"] = xr.full_like(node["lone_far_field_drift"], lone_far)
        node.attrs["far_field_formula"] = LONE_FAR_FIELD_REFRESHED
    line = f"{path.name}: lone far field {lone_far:+.6f}"
    if pair:
        bodies, _, inertia, stiffness = pair_bodies(gap, mesh, draft, node.attrs.get("symmetry") == "y-mirror")
        results, *_, motion = solve(bodies, inertia, stiffness, omega, depth)
        pair_far = far_field_drift(results, motion) / (WATER_DENSITY * GRAVITY)
        node["pair_far_field_drift"] = xr.full_like(node["pair_far_field_drift"], pair_far)
        node.attrs["far_field_formula"] = FAR_FIELD_FORMULA
        node.attrs["far_field_solved_on"] = f"{platform.node()} ({os.cpu_count()} cores), {time.time() - started:.0f} s"
        line += f", pair {pair_far:+.6f}"
    temporary = path.with_suffix(".tmp")
    node.to_netcdf(temporary, engine="h5netcdf")
    temporary.replace(path)
    return f"{line}; kD {kd:g} s/D {gap:g}, {time.time() - started:.0f} s"


def side_by_side(task, calls, workers: int = 1):
    """``task(*call)`` for each of ``calls``, yielding its results: here, in order, with one worker;
    else in ``workers`` spawned processes with one BLAS/OpenMP thread each (a GPU host's 16 cores:
    16 workers), as they finish."""
    if workers == 1:
        yield from (task(*call) for call in calls)
        return
    # One BLAS/OpenMP thread per worker: spawned workers read these when they load numpy.
    for name in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"
    with concurrent.futures.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn")) as pool:
        futures = [pool.submit(task, *call) for call in calls]
        for future in concurrent.futures.as_completed(futures):
            yield future.result()


def refresh_far_field(folder: Path, kd_nodes=None, gap_nodes=None, pair: bool = False, workers: int = 1) -> int:
    """``refresh_node`` on every node of ``folder`` (of ``kd_nodes``, ``gap_nodes`` where given),
    ``workers`` nodes side by side (one thread each, as ``build``'s). With ``pair``, a node whose
    two far fields are already of ``maruo_coefficients`` is left as it is, so a run killed part way
    resumes. Returns the nodes written."""
    paths, done = [], 0
    for path in sorted(folder.glob("*.nc")):
        with xr.open_dataset(path, engine="h5netcdf") as stored:
            kd, gap = float(stored.kD[0]), float(stored.gap_over_diameter[0])
            formula = stored.attrs.get("far_field_formula")
        if (kd_nodes is None or np.isclose(kd_nodes, kd).any()) and \
                (gap_nodes is None or np.isclose(gap_nodes, gap).any()):
            if pair and formula == FAR_FIELD_FORMULA:  # both far fields already of it: resumes
                done += 1
            else:
                paths.append(path)
    print(f"refreshing the far field{' (the pair solved again)' if pair else ''} of {len(paths)} nodes in {folder}"
          f"{f' on {workers} workers' if workers > 1 else ''}{f' ({done} already refreshed)' if done else ''}",
          flush=True)
    started = time.time()
    written = 0
    for line in side_by_side(refresh_node, [(path, pair) for path in paths], workers):
        written += 1
        print(f"{line}; {written}/{len(paths)} in {time.time() - started:.0f} s", flush=True)
    return written


def build(kd_nodes, gap_nodes, mesh, folder: Path, workers: int = 1, time_budget: float | None = None,
          draft: float = DRAFT, depth: float = DEPTH_OVER_DIAMETER) -> None:
    """Solve every node not already in ``folder`` (matching mesh), writing each as it is done, for
    disks of draft d/D ``draft`` in water of depth h/D ``depth`` (the table's by default).

    ``workers`` processes solve nodes side by side, one thread each (a GPU host's 16 cores: 16
    workers); with ``time_budget`` (s) no worker starts a node it expects to finish later than
    that after the build's start (it expects its longest node so far), so a run under a time limit
    ends with whole nodes only.
    """
    folder.mkdir(parents=True, exist_ok=True)
    # Gap by gap: each pass over kD is a cross-section of the table that is of use on its own.
    todo = [(kd, gap) for gap, kd in itertools.product(gap_nodes, kd_nodes)
            if not (node_path(folder, kd, gap).exists()
                    and xr.open_dataset(node_path(folder, kd, gap)).attrs.get("mesh") == repr(mesh))]
    print(f"{len(kd_nodes) * len(gap_nodes) - len(todo)} nodes already in {folder}, {len(todo)} to solve"
          f"{f' on {workers} workers' if workers > 1 else ''}", flush=True)
    started = time.time()
    finish_by = started + time_budget if time_budget else float("inf")
    solved = 0
    for line in side_by_side(solve_and_write, [(kd, gap, mesh, folder, finish_by, draft, depth) for kd, gap in todo],
                             workers):
        if line is None:
            continue
        solved += 1
        elapsed = time.time() - started
        print(f"{line}; {solved}/{len(todo)} in {elapsed:.0f} s", flush=True)
    print(f"solved {solved} of {len(todo)} nodes in {time.time() - started:.0f} s"
          f"{'; the rest did not fit the time budget: rerun to resume' if solved < len(todo) else ''}", flush=True)


#: CF attributes of the table's variables (dimensionless: D = 1, ρ = 1, g = 1 in the module's forms).
VARIABLE_ATTRIBUTES = {
    "excitation": ("1", "each disk's excitation (Froude-Krylov and diffraction) / (rho g a D^2), D^3 for pitch, "
                        "referred to the incident elevation at its own centre"),
    "motion": ("1", "free pair's motions per unit amplitude (surge, heave / a; pitch / (a/D))"),
    "added_mass": ("1", "added mass / (rho D^3) (D^4, D^5 with pitch), with the cross-disk terms"),
    "radiation_damping": ("1", "radiation damping / (rho omega D^3) (D^4, D^5 with pitch), with the cross-disk terms"),
    "drift_force": ("1", "each disk's mean surge drift / (rho g a^2 D), momentum flux through a cylinder midway "
                         "through the gap"),
    "drift_force_inner_surface": ("1", "the same through a cylinder a quarter of the gap from the disk's edge"),
    "pair_far_field_drift": ("1", "the pair's mean surge drift / (rho g a^2 D), far field (Maruo)"),
    "diffraction_force": ("1", "each disk's diffraction force / (rho g a D^2), from the diffraction problem"),
    "haskind_diffraction_force": ("1", "the same from each dof's radiation potential (Haskind's relation)"),
    "lone_excitation": ("1", "a lone disk's excitation, as excitation"),
    "lone_motion": ("1", "a lone free disk's motions, as motion"),
    "lone_added_mass": ("1", "a lone disk's added mass, as added_mass"),
    "lone_radiation_damping": ("1", "a lone disk's radiation damping, as radiation_damping"),
    "lone_drift_force": ("1", "a lone disk's mean drift through a cylinder of radius 0.75 D"),
    "lone_far_field_drift": ("1", "a lone disk's mean drift, far field"),
    "lone_diffraction_force": ("1", "a lone disk's diffraction force"),
    "lone_haskind_diffraction_force": ("1", "a lone disk's diffraction force from Haskind's relation"),
    "drift_sum_error": ("1", "(sum of the two disks' drifts - the pair's far-field drift) / |far field|"),
    "lone_drift_error": ("1", "(lone control-surface drift - lone far-field drift) / |far field|"),
    "control_surface_change": ("1", "largest change of a disk's drift between the two cylinders / largest drift"),
    "haskind_error": ("1", "|Haskind - diffraction problem's diffraction force| / |excitation|, per disk and dof"),
    "lone_haskind_error": ("1", "the same for the lone disk"),
}


def assemble_slice(folder: Path, whole_gaps: bool = True) -> xr.Dataset:
    """The nodes of ``folder`` (one draft and depth) merged over kD × s/D. ``whole_gaps``: only the
    gaps solved at every kD node (the pair forcing follows a pair's gap through all of them, so
    a gap with a hole would refuse those cases); else every node, NaN where one is missing."""
    nodes = [parts_to_complex(xr.open_dataset(path)) for path in sorted(folder.glob("*.nc"))]
    if not nodes:
        raise SystemExit(f"no nodes in {folder}: run the build first")
    if whole_gaps:
        solved = pd.DataFrame([(float(n.kD[0]), float(n.gap_over_diameter[0])) for n in nodes], columns=["kD", "gap"])
        counts = solved.groupby("gap")["kD"].nunique()
        whole = set(counts.index[counts == solved["kD"].nunique()])
        left = sorted(set(counts.index) - whole)
        if left:
            print(f"{folder.name}: gaps left out of the table (not solved at every kD yet): {left}")
        nodes = [n for n in nodes if float(n.gap_over_diameter[0]) in whole]
    mirrored = sum(node.attrs.get("symmetry") == "y-mirror" for node in nodes)
    pair_far_fields = sum(node.attrs.get("far_field_formula") == FAR_FIELD_FORMULA for node in nodes)
    # Nodes solved before a check was added lack its variables: NaN there, so that every node merges.
    names = set().union(*(node.data_vars for node in nodes))
    for index, node in enumerate(nodes):
        for name in names - set(node.data_vars):
            like = next(n[name] for n in nodes if name in n.data_vars)
            nodes[index][name] = xr.full_like(like.reindex_like(node, method=None), np.nan)
        nodes[index].attrs = {key: value for key, value in node.attrs.items()
                              if key not in ("omega", "elapsed_s", "symmetry", "solved_on", "far_field_formula",
                                             "far_field_solved_on")}
    table = xr.combine_by_coords(nodes, combine_attrs="drop_conflicts")
    table.attrs["symmetry"] = f"y-mirror on {mirrored} of {len(nodes)} nodes, none on the others"
    table.attrs["far_field_formula"] = (f"the lone disk's far-field drift by {FAR_FIELD_FORMULA} on every node (a node "
                                        f"solved before 2026-12-24 refreshed); the pair's on {pair_far_fields} of "
                                        f"{len(nodes)} nodes"
                                        + (", capytaine 3.0.0's on the others" if pair_far_fields < len(nodes) else ""))
    table.attrs["nodes"] = len(nodes)
    return table


def assemble(folders, out: Path, whole_gaps: bool = True) -> xr.Dataset:
    """The nodes of ``folders`` (one folder per slice: disks of one draft d/D on one depth h/D, all
    on the same mesh) merged into one table over d/D × h/D × kD × s/D, with the checks, written to
    ``out`` (CF-style NetCDF). A (d/D, h/D) pair no folder holds is NaN (the ``slices`` attribute
    names those solved). With ``whole_gaps`` the table keeps the gaps solved at every kD of every
    slice (``assemble_slice``)."""
    slices = [assemble_slice(Path(folder), whole_gaps) for folder in folders]
    for key in ("mesh", "capytaine_version"):
        values = {str(piece.attrs.get(key)) for piece in slices}
        if len(values) > 1:
            raise SystemExit(f"the slices differ in {key} ({sorted(values)}): one table takes one {key}")
    keys = [(float(piece.attrs["draft_over_diameter"]), float(piece.attrs["depth_over_diameter"])) for piece in slices]
    if len(set(keys)) < len(keys):
        raise SystemExit(f"two folders of one slice (d/D, h/D): {keys}")
    kd = [tuple(piece.kD.values) for piece in slices]
    if len(set(kd)) > 1:
        raise SystemExit(f"the slices have other kD nodes: {kd}")
    gaps = sorted(set.intersection(*(set(piece.gap_over_diameter.values.tolist()) for piece in slices)))
    for (draft, depth), piece in zip(keys, slices):
        if len(gaps) < piece.gap_over_diameter.size:
            print(f"d/D {draft:g}, h/D {depth:g}: gaps left out of the table (not solved in every slice yet): "
                  f"{sorted(set(piece.gap_over_diameter.values.tolist()) - set(gaps))}")
    symmetry = "; ".join(f"d/D {draft:g}, h/D {depth:g}: {piece.attrs['symmetry']}"
                         for (draft, depth), piece in sorted(zip(keys, slices)))
    far_field = "; ".join(f"d/D {draft:g}, h/D {depth:g}: {piece.attrs['far_field_formula']}"
                          for (draft, depth), piece in sorted(zip(keys, slices)))
    dropped = ("draft_over_diameter", "depth_over_diameter", "symmetry", "nodes", "far_field_formula")
    pieces = [piece.sel(gap_over_diameter=gaps).expand_dims(draft_over_diameter=[draft], depth_over_diameter=[depth])
              .assign_attrs({key: value for key, value in piece.attrs.items() if key not in dropped})
              for (draft, depth), piece in sorted(zip(keys, slices))]
    # An outer join: a (d/D, h/D) pair that no folder holds is NaN throughout.
    table = xr.merge(pieces, join="outer", compat="no_conflicts", combine_attrs="drop_conflicts")
    table = table.transpose("draft_over_diameter", "depth_over_diameter", "kD", "gap_over_diameter", ...)
    count = int(np.isfinite(table["drift_force"]).all("body").sum())
    table["drift_sum_error"] = (table["drift_force"].sum("body") - table["pair_far_field_drift"]) / \
        np.maximum(abs(table["pair_far_field_drift"]), 1e-6)
    table["lone_drift_error"] = (table["lone_drift_force"] - table["lone_far_field_drift"]) / \
        np.maximum(abs(table["lone_far_field_drift"]), 1e-6)
    table["control_surface_change"] = abs(table["drift_force_inner_surface"] - table["drift_force"]).max("body") / \
        np.maximum(abs(table["drift_force"]).max("body"), 1e-6)
    if "haskind_diffraction_force" in table:
        table["haskind_error"] = abs(table["haskind_diffraction_force"] - table["diffraction_force"]) / \
            abs(table["excitation"])
        table["lone_haskind_error"] = abs(table["lone_haskind_diffraction_force"] - table["lone_diffraction_force"]) / \
            abs(table["lone_excitation"])
    for name, (units, meaning) in VARIABLE_ATTRIBUTES.items():
        if name in table:
            table[name].attrs.update(units=units, long_name=meaning)
    table["kD"].attrs.update(units="1", long_name="wavenumber times disk diameter")
    table["gap_over_diameter"].attrs.update(units="1", long_name="gap between the disks' closest edges over the diameter")
    table["draft_over_diameter"].attrs.update(units="1", long_name="disk draft over diameter (d = m / (rho pi R^2))")
    table["depth_over_diameter"].attrs.update(units="1", long_name="water depth over disk diameter")
    table.attrs.update(
        title="Linear potential flow of two floating disks in line with the wave (per-disk excitation, coupled "
              "added mass and damping, free motions, each disk's mean drift), dimensionless",
        Conventions="CF-1.10", source="capytaine BEM, studies/pair_table.py",
        history=f"{datetime.datetime.now(datetime.timezone.utc).isoformat(timespec='seconds')}: assembled from "
                f"{count} nodes",
        nodes=count, symmetry=symmetry, far_field_formula=far_field,
        slices="; ".join(f"d/D {draft:g} on h/D {depth:g}" for draft, depth in sorted(keys)))
    out.parent.mkdir(parents=True, exist_ok=True)
    complex_to_parts(table).to_netcdf(out, engine="h5netcdf")
    return table


def report(folder: Path) -> pd.DataFrame:
    """The solved nodes as a table (one row each, ``node_row``)."""
    rows = [node_row(parts_to_complex(xr.open_dataset(path)).isel(kD=0, gap_over_diameter=0))
            for path in sorted(folder.glob("*.nc"))]
    columns = ["kD", "lambda_over_D", "s_over_D", "F1_back/lone", "F1_front/lone", "drift_back", "drift_front",
               "drift_lone", "front-back", "sum_vs_far", "surface_change", "haskind"]
    return pd.DataFrame(rows)[columns].sort_values(["kD", "s_over_D"]).reset_index(drop=True)


def interaction(node: xr.Dataset) -> dict:
    """What the pair forcing takes from a node (``floewarp.pair_hydrodynamics``): each disk's complex
    excitation over the lone disk's (surge, heave, pitch), each disk's drift less the lone disk's
    [ρ g a² D], and the cross-disk surge added mass and damping over the lone disk's surge ones."""
    lone = node["lone_excitation"].values
    excitation = node["excitation"].values / lone[None, :]
    drift = node["drift_force"].values - float(node["lone_drift_force"])
    added, damping = node["added_mass"].values, node["radiation_damping"].values
    return {"excitation_ratio": excitation, "drift_change": drift,
            "cross_added_mass": added[0, 0, 1, 0] / float(node["lone_added_mass"].values[0, 0]),
            "cross_damping": damping[0, 0, 1, 0] / float(node["lone_radiation_damping"].values[0, 0])}


def compare_with_table(folder: Path, table_folder: Path, pattern: str = "*.nc") -> pd.DataFrame:
    """Each node of ``folder`` (other disks, water or mesh) whose file name matches ``pattern``
    (``node_path``'s names: ``"*_gap0.050.nc"`` for one gap) beside the node of ``table_folder`` at
    the same kD and s/D: the surge excitation ratios, the drifts' changes, the cross surge added
    mass and damping, and the largest change of any excitation ratio (|Δ(pair/lone)|). This
    measures what carrying one slice's interaction over to other drafts and depths, or to another
    mesh, leaves out."""
    rows = []
    for path in sorted(folder.glob(pattern)):
        node = parts_to_complex(xr.open_dataset(path)).isel(kD=0, gap_over_diameter=0)
        kd, gap = float(node.kD), float(node.gap_over_diameter)
        reference_path = node_path(table_folder, kd, gap)
        if not reference_path.exists():
            continue
        reference = parts_to_complex(xr.open_dataset(reference_path)).isel(kD=0, gap_over_diameter=0)
        new, old = interaction(node), interaction(reference)
        row = {"kD": kd, "s_over_D": gap, "d_over_D": node.attrs["draft_over_diameter"],
               "h_over_D": node.attrs["depth_over_diameter"]}
        for index, name in enumerate(NAMES):
            row[f"F1_{name}/lone"] = abs(new["excitation_ratio"][index, 0])
            row[f"table F1_{name}/lone"] = abs(old["excitation_ratio"][index, 0])
        for index, name in enumerate(NAMES):
            row[f"drift_change_{name}"] = new["drift_change"][index]
            row[f"table drift_change_{name}"] = old["drift_change"][index]
        row["A12/A11"], row["table A12/A11"] = new["cross_added_mass"], old["cross_added_mass"]
        row["B12/B11"], row["table B12/B11"] = new["cross_damping"], old["cross_damping"]
        row["max |d ratio|"] = float(np.max(np.abs(new["excitation_ratio"] - old["excitation_ratio"])))
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["d_over_D", "h_over_D", "kD", "s_over_D"]).reset_index(drop=True)


def mirror_check(kd: float, gap: float, mesh: dict) -> dict:
    """One node solved without and with the pair's y-mirror symmetry: each one's time [s] and the
    largest difference of each kept quantity over its largest magnitude."""
    times, nodes = {}, {}
    for mirror in (False, True):
        started = time.perf_counter()
        nodes[mirror] = solve_node(kd, gap, mesh, mirror=mirror)
        times[mirror] = time.perf_counter() - started
    differences = {}
    for name in ("excitation", "added_mass", "radiation_damping", "drift_force", "pair_far_field_drift"):
        plain, mirrored = np.asarray(nodes[False][name].values), np.asarray(nodes[True][name].values)
        differences[name] = float(np.max(np.abs(plain - mirrored)) / max(np.max(np.abs(plain)), 1e-300))
    return {"plain_s": times[False], "mirrored_s": times[True], "differences": differences}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--quick", action="store_true", help="2 kD x 2 s/D nodes on a coarse mesh")
    parser.add_argument("--kd", type=float, nargs="*", help="kD nodes (default: the table's)")
    parser.add_argument("--gap", type=float, nargs="*", help="s/D nodes (default: the table's)")
    parser.add_argument("--nodes", type=Path, help="folder of the solved nodes (default: studies/pair_table_nodes, "
                                                   "or floewarp-output/pair_table_quick with --quick)")
    parser.add_argument("--assemble", action="store_true", help="merge the nodes of --slices (or the one folder "
                                                                 "--nodes) into --out")
    parser.add_argument("--slices", nargs="+", default=[f"{d:g}:{h:g}" for d, h in TABLE_SLICES], metavar="D:H",
                        help="with --assemble: the table's slices, d/D:h/D (default: "
                             + " ".join(f"{d:g}:{h:g}" for d, h in TABLE_SLICES) + ")")
    parser.add_argument("--report", action="store_true", help="print the solved nodes as a table (drifts in rho g a^2 D)")
    parser.add_argument("--out", type=Path, default=ROOT / "floewarp" / "data" / "pair_table.nc")
    parser.add_argument("--every-node", action="store_true", help="with --assemble: every solved node, NaN for the "
                                                                   "missing (default: the gaps solved at every kD)")
    parser.add_argument("--workers", type=int, default=1, help="nodes solved side by side, one thread each")
    parser.add_argument("--time-budget", type=float, help="s: start no node that would end later than this")
    parser.add_argument("--mirror-check", action="store_true", help="solve the first --kd, --gap node without and "
                                                                     "with the y-mirror symmetry; print both times and "
                                                                     "the differences (nothing is written)")
    parser.add_argument("--draft", type=float, default=DRAFT, help=f"d/D of the disks (default: the table's {DRAFT})")
    parser.add_argument("--depth", type=float, default=DEPTH_OVER_DIAMETER,
                        help=f"h/D of the water (default: the table's {DEPTH_OVER_DIAMETER})")
    parser.add_argument("--refined", action="store_true", help="solve on the refined mesh (disk_bodies.REFINED_MESH)")
    parser.add_argument("--wall-per-d", type=float, help="the mesh's wall panels per unit d/D (default: the mesh's "
                                                          "own; the wall gets ceil(this x d/D), at least its minimum)")
    parser.add_argument("--refresh-far-field", action="store_true",
                        help="write the lone disk's far-field drift with disk_bodies.maruo_coefficients into the "
                             "nodes of --nodes (or of the --draft, --depth, --refined folder), of --kd, --gap where "
                             "given; nothing else moves")
    parser.add_argument("--pair", action="store_true", help="with --refresh-far-field: the pair's far field too "
                                                             "(the pair solved again)")
    parser.add_argument("--compare", action="store_true", help="print the nodes of --nodes (or of the --draft, "
                                                                "--depth, --refined folder) beside the table's")
    args = parser.parse_args(argv)
    print(f"reproduce: python studies/pair_table.py {' '.join(sys.argv[1:] if argv is None else argv)}".strip())
    import capytaine as cpt  # the [hydro] extra: this study only

    cpt.set_logging("ERROR")
    mesh = QUICK["mesh"] if args.quick else (REFINED_MESH if args.refined else MESH)
    if args.wall_per_d is not None:
        mesh = {**mesh, "wall_per_D": args.wall_per_d}
    table_folder = TABLE_FOLDER
    # Nodes of other disks, water or mesh go to a folder of their own beside the table's: never into its slices.
    quick_folder = ROOT / "floewarp-output" / "pair_table_quick" / node_folder(args.draft, args.depth).relative_to(table_folder)
    folder = args.nodes or (quick_folder if args.quick else node_folder(args.draft, args.depth, args.refined))
    if args.compare:
        print(compare_with_table(folder, table_folder).to_string(float_format="%.4g"))
        return
    if args.report:
        print(report(folder).to_string(float_format="%.4g"))
        return
    if args.refresh_far_field:
        written = refresh_far_field(folder, args.kd, args.gap, pair=args.pair, workers=args.workers)
        print(f"refreshed the far field of {written} nodes in {folder}")
        return
    if args.assemble:
        folders = [args.nodes] if args.nodes else [node_folder(*map(float, key.split(":"))) for key in args.slices]
        table = assemble(folders, args.out, whole_gaps=not args.every_node)
        print(table[["drift_force", "pair_far_field_drift", "drift_sum_error", "lone_drift_error"]].to_dataframe()
              .to_string(float_format="%.4g"))
        print(f"wrote {args.out}")
        return
    kd = np.array(args.kd) if args.kd else (QUICK["kd"] if args.quick else KD_NODES)
    gap = np.array(args.gap) if args.gap else (QUICK["gap"] if args.quick else GAP_NODES)
    if args.mirror_check:
        check = mirror_check(float(kd[0]), float(gap[0]), mesh)
        print(f"kD {kd[0]:g}, s/D {gap[0]:g}: {check['plain_s']:.0f} s without the mirror, {check['mirrored_s']:.0f} s "
              f"with it ({check['plain_s'] / check['mirrored_s']:.2f} x); largest relative differences: "
              + ", ".join(f"{name} {value:.1e}" for name, value in check["differences"].items()))
        return
    build(kd, gap, mesh, folder, workers=args.workers, time_budget=args.time_budget, draft=args.draft,
          depth=args.depth)


if __name__ == "__main__":
    main()
