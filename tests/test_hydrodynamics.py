"""The shipped potential-flow table (``floewarp.hydrodynamics``, made by
``studies/hydrodynamic_table.py`` with capytaine): its physics checked against identities of
linear potential flow that the BEM does not impose, its mesh convergence, and the interpolation
floewarp does at run time."""

import numpy as np
import pytest

from floewarp.dispersion import group_velocity
from floewarp.hydrodynamics import (HydrodynamicTable, TableRangeError, disk_hydrodynamics, excitation_sin_cos,
                                    mean_drift_force, shipped_table)

RHO, G, D = 1000.0, 9.81, 1.0  # the table's own units: unit diameter


def _lines():
    """(table, kD, kh, d/D, k, h, ω) over every solved node, in the table's unit-diameter frame."""
    table = shipped_table()
    kd, kh, draft = np.meshgrid(*(table.nodes[a] for a in ("kD", "kh", "draft_over_diameter")), indexing="ij")
    k = kd / D
    depth = kh / k
    omega = np.sqrt(G * k * np.tanh(kh))
    return table, kd, kh, draft, k, depth, omega


def test_haskind_relation_links_excitation_and_radiation_damping():
    """Haskind–Newman: the radiation damping of a mode equals the energy its excitation force
    radiates, B_jj = k ∫|X_j(β)|² dβ / (8π ρ g c_g); for an axisymmetric body B₁₁ = k|X₁|²/(8ρ g c_g),
    B₃₃ = k|X₃|²/(4ρ g c_g) and B₅₅ = k|X₅|²/(8ρ g c_g). The BEM computes excitation (diffraction)
    and damping (radiation) from different problems. For kD ≤ 6.4 (λ ≥ D) they agree within 4 % of
    the mode's largest damping along kD, in every mode, draft and depth (the clustered mesh; a
    uniform one misses by up to 18 %); up to the table's kD = 12.8, where 64 panels around the rim
    are 10 per wavelength, surge and pitch (what the forcing uses) within 6 %, heave within 20 %."""
    table, kd, kh, draft, k, depth, omega = _lines()
    cg = group_velocity(omega, k, depth)
    pairs = {
        "surge": (table.values["surge_damping"] * RHO * omega * D**3,
                  k * np.abs(table.values["surge_excitation"] * RHO * G * D**2) ** 2 / (8 * RHO * G * cg), 0.06),
        "heave": (table.values["heave_damping"] * RHO * omega * D**3,
                  k * np.abs(table.values["heave_excitation"] * RHO * G * D**2) ** 2 / (4 * RHO * G * cg), 0.20),
        "pitch": (table.values["pitch_damping"] * RHO * omega * D**5,
                  k * np.abs(table.values["pitch_excitation"] * RHO * G * D**3) ** 2 / (8 * RHO * G * cg), 0.06),
    }
    for mode, (damping, haskind, everywhere) in pairs.items():
        solved = np.isfinite(damping)
        scale = np.nanmax(np.abs(haskind), axis=0, keepdims=True)  # per (kh, d/D) line
        error = np.abs(damping - haskind) / scale
        assert np.nanmax(error[solved & (kd <= 6.5)]) < 0.04, (mode, np.nanmax(error[solved & (kd <= 6.5)]))
        assert np.nanmax(error[solved]) < everywhere, (mode, np.nanmax(error[solved]))


def test_long_wave_surge_follows_the_water_where_eq5_lags_by_its_added_mass():
    """For λ/D ≥ 10 a thin disk's potential-flow surge RAO ξ₁ tanh(kh)/a tends to 1 (the disk moves
    with the water: the excitation is (m + A₁₁) times the water's acceleration): within 3 % for
    d/D ≤ 0.04 (the lab's 0.024, pancakes, thin plates). Thicker floes lag by up to 8 % at
    λ/D = 10 (the surge–pitch coupling grows with the draft). Eq. 5 forces only m: its RAO is
    1/(1 + c_m); with c_m = A₁₁/m from the same table the two differ by that added-mass fraction
    c_m/(1 + c_m) and, for thin floes, by no more than 2 % beyond it (the seed paper measures
    ≈ 1 above λ/D = 6.7, Fig. 3a)."""
    table, kd, kh, draft, k, depth, omega = _lines()
    long_wave = (2 * np.pi / kd >= 10) & np.isfinite(table.values["surge_added_mass"])
    thin = long_wave & (draft <= 0.04)
    rao = np.abs(table.values["surge_rao"]) * np.tanh(kh)
    mass = RHO * np.pi * D**2 / 4 * draft * D
    c_m = table.values["surge_added_mass"] * RHO * D**3 / mass
    eq5 = 1 / (1 + c_m)
    assert thin.sum() > 20
    assert np.max(np.abs(rao[thin] - 1)) < 0.03
    assert np.max(np.abs(rao[long_wave] - 1)) < 0.08
    assert np.max(np.abs(rao[thin] - eq5[thin]) - c_m[thin] / (1 + c_m[thin])) < 0.02


def test_the_mesh_is_converged_and_the_table_says_by_how_much():
    """The table records the largest change of each coefficient when its mesh is refined (1.5×
    the panels along the radius and around, twice the wall panels) along the kD lines of the
    thinnest and thickest drafts: under 1.5 % for the surge and pitch coefficients, the RAOs and
    the mean drift (what the forcing uses), under 4 % for heave."""
    table = shipped_table()
    changes = dict(zip(table.attrs["refinement_variables"], table.attrs["refinement_changes"]))
    assert set(changes) >= {"surge_added_mass", "surge_damping", "surge_excitation", "surge_rao", "drift_force"}
    for name, change in changes.items():
        assert change < (0.04 if name.startswith("heave_") and not name.endswith("rao") else 0.015), (name, change)
    assert "capytaine" in table.attrs["source"] and table.attrs["capytaine_version"]
    assert "radial" in table.attrs["mesh"]


def test_mean_drift_is_down_wave_and_quadratic_in_amplitude():
    """Maruo's far-field mean drift on a body that absorbs nothing is along the wave (≥ 0): every
    solved node is, to the far-field formula's noise (1 % of the line's largest drift). The force a
    case gets is quadratic in its amplitude: doubling a quadruples it, in the table's function
    and in what simulate packs for M_d = "auto"."""
    table = shipped_table()
    drift = table.values["drift_force"]
    scale = np.nanmax(np.abs(drift), axis=0, keepdims=True)
    assert np.all(drift[np.isfinite(drift)] >= -0.01 * np.broadcast_to(scale, drift.shape)[np.isfinite(drift)])
    assert np.nanmax(drift) > 0
    coefficient = np.array([0.7, 2.0])
    np.testing.assert_allclose(mean_drift_force(0.04, coefficient), 4 * mean_drift_force(0.02, coefficient), rtol=1e-15)

    import floewarp

    cases = floewarp.paper_cases().head(1)
    forces = [floewarp.validate_cases(cases.assign(M_d="auto", amplitude=a))["M_d"].iloc[0] for a in (0.01, 0.02)]
    assert forces[0] > 0
    np.testing.assert_allclose(forces[1], 4 * forces[0], rtol=1e-12)


def test_interpolation_returns_the_node_at_a_node_and_lies_between_neighbours():
    """At a node the interpolation returns the stored value exactly (every weight is 0 or 1); half
    way (in log kD) between two nodes it lies between their values, for every variable."""
    table = shipped_table()
    nodes = table.nodes
    for i, j, l in [(0, 2, 1), (5, 3, 0), (len(nodes["kD"]) - 1, len(nodes["kh"]) - 1, len(nodes["draft_over_diameter"]) - 1),
                    (12, 4, 2)]:
        values, inside = table.interpolate(nodes["kD"][i], nodes["kh"][j], nodes["draft_over_diameter"][l])
        if not np.isfinite(table.values["surge_added_mass"][i, j, l]):
            assert not inside
            continue
        assert inside
        for name, stored in table.values.items():
            assert values[name] == stored[i, j, l], name
    middle = np.sqrt(nodes["kD"][10] * nodes["kD"][11])
    values, _ = table.interpolate(middle, nodes["kh"][3], nodes["draft_over_diameter"][1])
    for name in ("surge_added_mass", "surge_damping", "drift_force"):
        pair = table.values[name][10:12, 3, 1]
        assert min(pair) <= values[name] <= max(pair), name


def test_runtime_response_is_capytaines_rao_at_the_nodes():
    """floewarp solves the three-degree-of-freedom response of each case at run time from the
    interpolated coefficients and the case's own mass, thickness and mooring. For the table's own
    free disk (thickness = draft / the table's density ratio, no mooring) that solve equals
    capytaine's RAO (capytaine.post_pro.rao) stored in the table within 0.3 % of the largest
    response, in surge, heave and pitch, at every solved node of a lab-like draft: the table keeps
    the surge–pitch couplings symmetrised, (A₁₅ + A₅₁)/2, which the BEM gives equal to about that."""
    table, kd, kh, draft, k, depth, omega = _lines()
    ratio = table.attrs["density_ratio"]
    column = 1  # d/D = 0.02
    solved = np.isfinite(table.values["surge_added_mass"][:, :, column])
    d = draft[:, :, column][solved] * D
    mass = RHO * np.pi * D**2 / 4 * d
    result = disk_hydrodynamics(k[:, :, column][solved], omega[:, :, column][solved], depth[:, :, column][solved], D,
                                mass, d / ratio, RHO, G)
    for name, scale in (("surge_rao", 1.0), ("heave_rao", 1.0), ("pitch_rao", k[:, :, column][solved])):
        stored = table.values[name][:, :, column][solved] * scale
        np.testing.assert_allclose(result[name], stored, rtol=0, atol=3e-3 * np.max(np.abs(stored)), err_msg=name)


def test_eq5_slope_force_is_the_potential_form_with_no_diffraction():
    """The kernel's potential force is â (F_s sin θ + F_c cos θ) with (F_s, F_c) = (Re F̂, Im F̂);
    Eq. 5's slope force −m g ∂η/∂x = −m g k â cos θ is that form with F̂ = −i m g k."""
    m, k = 1.2, 1.6
    sin_part, cos_part = excitation_sin_cos(-1j * m * G * k)
    theta = np.linspace(0, 7, 50)
    np.testing.assert_allclose(sin_part * np.sin(theta) + cos_part * np.cos(theta), -m * G * k * np.cos(theta),
                               atol=1e-12)


def test_cases_outside_the_table_are_refused_by_name():
    """A case whose kD, kh or d/D lies outside the table, or whose mass would sink it, is refused
    with its label, its kD/kh/d/D and the table's range, and nothing is computed."""
    lab = dict(omega=2 * np.pi, depth=0.83, diameter=0.4, mass=1.2, thickness=0.015, water_density=1000.0, gravity=9.81)
    with pytest.raises(TableRangeError, match=r"case\(s\) 'short'.*kD.*covers kD in"):
        disk_hydrodynamics(np.array([60.0]), **lab, labels=["short"])
    with pytest.raises(TableRangeError, match=r"case\(s\) 'shallow'.*kh ≥"):
        disk_hydrodynamics(np.array([1.6]), **{**lab, "depth": 0.1}, labels=["shallow"])
    with pytest.raises(TableRangeError, match="would not float"):
        disk_hydrodynamics(np.array([1.6]), **{**lab, "mass": 5.0}, labels=["heavy"])


def test_a_table_read_from_a_file_is_the_shipped_one(tmp_path):
    """HydrodynamicTable.read of a NetCDF copy gives the same nodes and values (the study's file
    format is the one floewarp reads)."""
    import shutil
    from importlib import resources

    with resources.as_file(resources.files("floewarp") / "data" / "hydrodynamic_table.nc") as path:
        shutil.copy(path, tmp_path / "copy.nc")
    copy = HydrodynamicTable.read(tmp_path / "copy.nc")
    for name, values in shipped_table().values.items():
        np.testing.assert_array_equal(copy.values[name], values)


def test_capytaine_reproduces_a_node_of_the_shipped_table():
    """With capytaine installed (the [hydro] extra), the table study's own solver at one node (the
    lab's d/D node 0.02, kh 2.4, kD = 2.0) gives the stored coefficients within 0.1 % (the table
    stores float32, and capytaine's threaded sums move the fourth digit of A₁₁ from run to run):
    the shipped table is what its study computes."""
    pytest.importorskip("capytaine")
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "studies"))
    import hydrodynamic_table as study

    table = shipped_table()
    i, j, l = 16, 3, 1
    kd, kh, draft = table.nodes["kD"][i], table.nodes["kh"][j], table.nodes["draft_over_diameter"][l]
    body, inertia, stiffness, _, _ = study.disk_body(draft, study.MESH, table.attrs["density_ratio"])
    node = study.dimensionless(kd, kh, *study.solve_node(body, inertia, stiffness, kd, kh))
    for name in ("surge_added_mass", "surge_damping", "surge_excitation", "heave_excitation", "surge_rao"):
        np.testing.assert_allclose(node[name], table.values[name][i, j, l], rtol=1e-3, err_msg=name)
