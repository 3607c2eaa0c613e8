"""What the potential-flow studies share: the lab disk's mesh and mass properties for capytaine.

``studies/hydrodynamic_table.py`` (a lone floating disk) and ``studies/pair_table.py`` (two disks
in line with the wave) solve the same disk, meshed the same way; this module holds it.
"""

from __future__ import annotations

import numpy as np

DOFS = ("Surge", "Heave", "Pitch")
#: The mesh, per unit diameter: radial panels (clustered at the rim), panels around, and side-wall
#: panels (clustered at the bottom corner): wall_per_D per unit diameter of draft, at least wall_min.
MESH = {"radial": 16, "around": 64, "wall_per_D": 50, "wall_min": 2}
REFINED_MESH = {"radial": 24, "around": 96, "wall_per_D": 100, "wall_min": 4}
WATER_DENSITY = 1000.0
GRAVITY = 9.81
DIAMETER = 1.0
# Kochin angles: 3° apart, one past each end of [0, 2π] (the far-field drift differentiates them at β = 0).
THETA = np.arange(-1, 122) * (2.0 * np.pi / 120)


def disk_body(draft_over_diameter: float, mesh: dict, density_ratio: float):
    """capytaine FloatingBody of the wetted part of a uniform disk of unit diameter, with a lid."""
    import capytaine as cpt  # the optional extra [hydro]: this study only

    radius = DIAMETER / 2
    draft = draft_over_diameter * DIAMETER
    radii = radius * np.sin(0.5 * np.pi * np.linspace(0.0, 1.0, mesh["radial"] + 1))
    wall_panels = max(mesh["wall_min"], int(np.ceil(mesh["wall_per_D"] * draft / DIAMETER)))
    # The flow turns the bottom corner: wall nodes z = −d cos(πs/2), dense there. With two uniform
    # wall panels a d/D = 0.16 disk misses Haskind's relation in pitch by 29 %, with these (8) by 3 %.
    heights = -draft * np.cos(0.5 * np.pi * np.linspace(0.0, 1.0, wall_panels + 1))
    profile = [(r, 0.0, -draft) for r in radii] + [(radius, 0.0, z) for z in heights[1:]]
    hull = cpt.RotationSymmetricMesh.from_profile_points(np.array(profile), n=mesh["around"])
    lid = cpt.RotationSymmetricMesh.from_profile_points(np.array([(r, 0.0, -1e-3 * draft) for r in radii]),
                                                        n=mesh["around"])
    mass, inertia, stiffness, _ = disk_mass_properties(draft_over_diameter, density_ratio)
    body = cpt.FloatingBody(mesh=hull, lid_mesh=lid, dofs=cpt.rigid_body_dofs(rotation_center=(0, 0, 0)),
                            mass=mass, center_of_mass=(0.0, 0.0, -draft + 0.5 * draft / density_ratio))
    return body.with_only_dofs(list(DOFS)), inertia, stiffness, hull.nb_faces, lid.nb_faces


def mirrored_body(body):
    """``body`` (a disk of ``disk_body``) with its hull and lid as capytaine ReflectionSymmetricMesh
    across the x-z plane (y = 0): the half y > 0 of the same panels (the rotation's panels have
    edges on y = 0 when ``around`` is even), mirrored. A pair of such disks translated along x keeps
    the symmetry when joined, and the BEM then solves two half-size systems instead of one."""
    import capytaine as cpt  # the optional extra [hydro]: this study only

    def half_of(mesh):
        full = mesh.merged()
        upper = np.flatnonzero(full.faces_centers[:, 1] > 1e-12)
        if 2 * upper.size != full.nb_faces:
            raise ValueError(f"mesh of {full.nb_faces} faces is not split in two by y = 0 (an odd 'around'?)")
        return cpt.ReflectionSymmetricMesh(half=full.extract_faces(upper), plane="xOz")

    return cpt.FloatingBody(mesh=half_of(body.mesh), lid_mesh=half_of(body.lid_mesh), dofs=body.dofs,
                            mass=body.mass, center_of_mass=body.center_of_mass, name=body.name)


def disk_mass_properties(draft_over_diameter: float, density_ratio: float):
    """Mass [kg], the 3×3 inertia matrix about the waterplane's centre (surge, heave, pitch), the
    hydrostatic stiffness, and the thickness [m] of a uniform free-floating disk of unit diameter
    (Archimedes: m = ρ π R² d; centre of gravity at z_g = T/2 − d)."""
    radius = DIAMETER / 2
    draft = draft_over_diameter * DIAMETER
    thickness = draft / density_ratio
    mass = WATER_DENSITY * np.pi * radius**2 * draft
    z_g = 0.5 * thickness - draft
    pitch_inertia = mass * (radius**2 / 4 + thickness**2 / 12) + mass * z_g**2
    inertia = np.array([[mass, 0, mass * z_g], [0, mass, 0], [mass * z_g, 0, pitch_inertia]])
    heave = WATER_DENSITY * GRAVITY * np.pi * radius**2
    pitch = WATER_DENSITY * GRAVITY * np.pi * radius**4 / 4 + mass * GRAVITY * (-0.5 * draft - z_g)
    stiffness = np.diag([0.0, heave, pitch])
    return mass, inertia, stiffness, thickness


def maruo_coefficients(omega: float, wavenumber: float, depth: float, rho: float = WATER_DENSITY):
    """The two constants of the far-field (Maruo) mean drift in surge for a wave along +x, with
    capytaine's Kochin function H(θ) = (1/4π) ∫ σ cosh k(ζ+h)/cosh kh e^{−ik(ξ cos θ + η sin θ)} dS:
    F_x = −c₁ Im H̃(0) − c₂ ∫ |H̃|² cos θ dθ, H̃ = i H of the total scattered field [N per m² of wave
    amplitude]. Returns (c₁, c₂).

    Deep water: c₁ = 2πρω, c₂ = 2πρk² (capytaine's). Depth h: the far field of the finite-depth
    Green function is 2πi C₀ cosh k(z+h) cosh k(ζ+h) H₀(kR), C₀ = (k² − ν²)/(h(k² − ν²) + ν),
    ν = ω²/g, so a scattered wave's amplitude carries C₀ cosh² kh / k = 1/(2n tanh kh) of its
    deep-water value (n = ½(1 + 2kh/sinh 2kh), the group over the phase velocity), and the depth
    integral of the product of two waves 2n tanh kh of its deep value; with the incident wave's
    potential g a/ω and ω² = g k tanh kh this gives c₁ = 2πρω / tanh kh and
    c₂ = 2πρk² / (2n tanh kh). capytaine 3.0.0's ``far_field_mean_drift_force`` takes c₁ = 2πρω
    and c₂ = 2πρk² tanh kh / (2n) at every depth, which is its deep-water pair only as kh → ∞: at
    kh 1.8 it puts a lone disk's drift 5 % below these constants' (docs/pair.md, "The h/D axis";
    ``studies/finite_depth_drift.py`` checks them against the energy the disk radiates).
    """
    if not np.isfinite(depth) or wavenumber * depth > 20.0:
        return 2 * np.pi * rho * omega, 2 * np.pi * rho * wavenumber**2
    kh = wavenumber * depth
    twice_n = 1.0 + 2.0 * kh / np.sinh(2.0 * kh)
    return 2 * np.pi * rho * omega / np.tanh(kh), 2 * np.pi * rho * wavenumber**2 / (twice_n * np.tanh(kh))


def maruo_surge_drift(kochin_total: np.ndarray, theta: np.ndarray, omega: float, wavenumber: float, depth: float,
                      rho: float = WATER_DENSITY) -> float:
    """Mean surge drift [N per m² of wave amplitude] on everything that scatters, for a wave along
    +x (β = 0): ``maruo_coefficients``' formula on capytaine's Kochin function of the total scattered
    field (diffraction plus the radiation of the free motions) at the angles ``theta`` (which reach
    past 0 and 2π, as THETA); H(0) interpolated linearly and the integral by the trapezoidal rule
    over [0, 2π], as capytaine does."""
    c1, c2 = maruo_coefficients(omega, wavenumber, depth, rho)
    forward, scattered = maruo_terms(kochin_total, theta, np.cos)
    return float(-c1 * forward - c2 * scattered)


def maruo_terms(kochin_total: np.ndarray, theta: np.ndarray, weight=np.cos) -> tuple[float, float]:
    """The far field's two terms from capytaine's Kochin function of the total scattered field at
    the angles ``theta`` (past 0 and 2π, as THETA), H̃ = i H: (Im H̃(0), H(0) interpolated linearly;
    ∫ |H̃|² weight(θ) dθ over [0, 2π] by the trapezoidal rule, as capytaine does). ``weight``: cos for
    the surge drift (``maruo_surge_drift``), 1 for the energy the scattered waves carry."""
    total = 1j * np.asarray(kochin_total)
    inside = (theta >= 0.0) & (theta <= 2.0 * np.pi)
    return (float(np.interp(0.0, theta, total.imag)),
            float(np.trapezoid(np.abs(total[inside])**2 * weight(theta[inside]), theta[inside])))
