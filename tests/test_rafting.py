"""Rafting and overwash of disks without edge barriers (kernels/rafting.py, docs/rafting.md)."""

import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.hydrodynamics import disk_hydrodynamics, excitation_sin_cos
from floewarp.paper import paper_cases

from rafting_reference import STICK_SPEED, rafted_pair

DATA = Path(__file__).parent / "data"
LAB_MASS, LAB_D, GRAVITY = 1.2, 0.4, 9.81


def _geometry(poses):
    """Corners and contact kind of pairs of floes, through the kernel's own @wp.func."""
    import warp as wp

    from floewarp.device import warp
    from floewarp.kernels.rafting import contact_kind, floe_corners

    warp()

    @wp.kernel
    def evaluate(pose: wp.array2d(dtype=wp.float64), corners: wp.array3d(dtype=wp.float64),
                 kinds: wp.array(dtype=wp.int32)):
        i = wp.tid()
        bb1, bt1, fb1, ft1 = floe_corners(pose[i, 0], pose[i, 1], pose[i, 2], pose[i, 6], pose[i, 7], pose[i, 8])
        bb2, bt2, fb2, ft2 = floe_corners(pose[i, 3], pose[i, 4], pose[i, 5], pose[i, 6], pose[i, 7], pose[i, 8])
        for j in range(2):
            corners[i, 0, j] = bb1[j]
            corners[i, 1, j] = bt1[j]
            corners[i, 2, j] = fb1[j]
            corners[i, 3, j] = ft1[j]
            corners[i, 4, j] = bb2[j]
            corners[i, 5, j] = bt2[j]
            corners[i, 6, j] = fb2[j]
            corners[i, 7, j] = ft2[j]
        kinds[i] = contact_kind(fb1, ft1, bb2, bt2)

    pose = wp.array(np.asarray(poses, dtype=np.float64), dtype=wp.float64)
    corners = wp.zeros((len(poses), 8, 2), dtype=wp.float64)
    kinds = wp.zeros(len(poses), dtype=wp.int32)
    wp.launch(evaluate, dim=len(poses), inputs=[pose, corners, kinds])
    return corners.numpy(), kinds.numpy()


def test_corners_and_contact_kind_of_two_tilted_rectangles_by_hand():
    """floe_corners rotates a D × T rectangle rigidly about its waterline centre, draft d below it,
    and contact_kind calls rafting when one face lies wholly above the other (the authors' test).
    Worked by hand for D = 0.4, T = 0.015, d = 0.01 and tilts tan Θ = ±0.75 (cos 0.8, sin ±0.6):
    floe 1 at (0, 0) tilted up has bottom centre (0.006, −0.008) and front corners (0.166, 0.112)
    and (0.157, 0.124)."""
    D, T, d = 0.4, 0.015, 0.01
    poses = [
        [0.0, 0.0, 0.75, 0.4, 0.05, -0.75, D, T, d],   # floe 2 tilted down, 0.05 m up: its back face is higher
        [0.0, 0.0, 0.75, 0.4, 0.0, 0.75, D, T, d],     # floe 2 parallel: its back face is 0.24 m lower
        [0.0, 0.0, 0.75, 0.4, 0.005, -0.75, D, T, d],  # the faces' extents overlap by 7 mm: a collision
    ]
    corners, kinds = _geometry(poses)
    np.testing.assert_allclose(corners[0, :4], [[-0.154, -0.128], [-0.163, -0.116], [0.166, 0.112], [0.157, 0.124]],
                               atol=1e-15)
    # Floe 2, tilted down (sin −0.6, normal (0.6, 0.8)), waterline centre (0.4, 0.05): bottom centre
    # (0.394, 0.042), back corners (0.234, 0.162) and (0.243, 0.174).
    np.testing.assert_allclose(corners[0, 4:6], [[0.234, 0.162], [0.243, 0.174]], atol=1e-15)
    np.testing.assert_allclose(corners[1, 4:6], [[0.246, -0.128], [0.237, -0.116]], atol=1e-15)
    np.testing.assert_allclose(corners[2, 4:6], [[0.234, 0.117], [0.243, 0.129]], atol=1e-15)
    assert kinds.tolist() == [2, 1, 0]  # front on top, back on top, collision
    # Each rectangle keeps its shape: sides D and T, at right angles.
    for floe in (corners[0, :4], corners[0, 4:]):
        bb, bt, fb, ft = floe
        assert math.isclose(np.linalg.norm(fb - bb), D, abs_tol=1e-15)
        assert math.isclose(np.linalg.norm(bt - bb), T, abs_tol=1e-15)
        assert abs(np.dot(fb - bb, bt - bb)) < 1e-15


def test_paper_cases_agree_with_the_bits_before_rafting(paper_result):
    """The paper's 22 conditions (disks with barriers) give what they gave before rafting and
    overwash existed (tests/data/paper_bits.json, captured at commit 56f8a53), but for rounding:
    the same collision counts and the same accepted and rejected steps, case for case, and every
    statistic and event within 1e-9 relative (event times within 1e-9 s, gaps within 1e-12 m, the
    smallest gap, sampled, within 1e-9 m). They were bit-identical until the CPU build contracted
    multiply-adds (``kernels/build_options.py``; measured since: 3e-12 relative at most in the
    statistics, 1.5e-12 s in the event times) and the step controller took its factor in float32
    (2e-10 relative in the event velocities, 1.7e-10 m in one smallest gap)."""
    bits = json.loads((DATA / "paper_bits.json").read_text())
    summary = paper_result.summary
    assert [str(label) for label in summary.index] == bits["labels"]
    for column, values in bits["summary"].items():
        before = np.array([float.fromhex(v) for v in values])
        now = summary[column].to_numpy(dtype=float)
        if column in ("n_collisions", "steps_accepted", "steps_rejected"):
            np.testing.assert_array_equal(now, before, err_msg=column)
        elif column == "min_gap":
            # Sampled at the dense output's points, which move with the step sequence: 1.7e-10 m
            # measured since the step controller's factor is taken in float32 (kernels/integrators.py).
            np.testing.assert_allclose(now, before, rtol=0.0, atol=1e-9, err_msg=column)
        else:
            np.testing.assert_allclose(now, before, rtol=1e-9, atol=1e-12, err_msg=column)
    for column, values in bits["events"].items():
        before = np.array([float.fromhex(v) for v in values])
        now = paper_result.events[column].to_numpy(dtype=float)
        if column == "t":
            np.testing.assert_allclose(now, before, rtol=0.0, atol=1e-9, err_msg=column)
        else:
            np.testing.assert_allclose(now, before, rtol=1e-9, atol=1e-12, err_msg=column)
    assert (summary["n_rafting"] == 0).all() and not summary["rafted"].any()
    assert (paper_result.events["kind"] == "collision").all()


def test_barrier_height_moves_only_the_overwash():
    """With barriers, the barrier's height enters only the overwash test: two heights give the same
    bits in every other output, and a 1 m barrier is never overwashed."""
    cases = paper_cases().iloc[[0, 9, 20]]
    low = floewarp.simulate(cases.assign(edge_barrier=True, barrier_height=0.0)).summary
    high = floewarp.simulate(cases.assign(barrier_height=1.0)).summary
    for column in ("n_collisions", "f_col", "v_col_mean", "min_gap", "relative_surge", "steps_accepted"):
        np.testing.assert_array_equal(low[column].to_numpy(), high[column].to_numpy(), err_msg=column)
    assert (high["overwash_fraction"] == 0).all()
    assert low["overwash_fraction"].max() > 0


@pytest.fixture(scope="module")
def free_grid():
    """The lab disks without barriers over a/s0 0.5–2 × λ/D 1.7–12, default inputs."""
    cases = floewarp.grid(a_over_s0=[0.5, 1, 2], wavelength_over_D=[1.7, 2.7, 4, 6.7, 12], edge_barrier=False)
    return floewarp.simulate(cases, trajectories=True, sample_rate=200.0)


def test_disks_with_barriers_never_raft_and_free_disks_raft_only_in_short_steep_waves(free_grid):
    """A disk with a barrier cannot raft; without barriers, rafting (one edge above the other at
    contact) needs a wave whose curvature over a diameter lifts one edge past the other's
    thickness: none at λ/D ≥ 4 for a ≤ 40 mm, but some at λ/D = 1.7 (the seed's Bennetts &
    Williams 2015: collisions turn into rafting at large steepness). Every rafting event is
    counted in n_collisions and logged with kind 'rafting'. Disks with barriers and the option
    overwash_damping take the whole kernel, whose contact classifier (not the barrier build's
    absence of one) must keep them from rafting: they collide in the short waves, and never raft."""
    grid = floewarp.grid(a_over_s0=[0.5, 1, 2], wavelength_over_D=[1.7, 2.7, 4, 6.7, 12])
    barrier = floewarp.simulate(grid)
    assert (barrier.summary["n_rafting"] == 0).all()
    damped = floewarp.simulate(grid.assign(overwash_damping=0.5)).summary
    assert (damped["n_rafting"] == 0).all()
    assert (damped.loc[damped["wavelength_over_D"] == 1.7, "n_collisions"] > 0).all()
    s = free_grid.summary
    long = s["wavelength_over_D"] >= 4
    assert (s.loc[long, "n_rafting"] == 0).all()
    assert (s.loc[s["wavelength_over_D"] == 1.7, "n_rafting"] > 0).all()
    assert (s["n_rafting"] <= s["n_collisions"]).all()
    events = free_grid.events
    per_case = events.groupby("case")["kind"].apply(lambda k: int((k == "rafting").sum()))
    logged = s["events_logged"] == s["n_collisions"]
    np.testing.assert_array_equal(per_case.reindex(s.index, fill_value=0)[logged], s.loc[logged, "n_rafting"])
    assert s.loc[s["n_rafting"] > 0, "max_overlap"].gt(0).all()
    assert (s.loc[s["n_rafting"] == 0, "max_overlap"] == 0).all()


def test_no_interpenetration_outside_the_rafted_state(free_grid):
    """Outside the rafted state the disks never overlap beyond the contact location's tolerance:
    min_gap (tracked only while not rafted) ≥ −1e-9 m for every case, rafted ones included."""
    assert free_grid.summary["min_gap"].min() >= -1e-9


def _edge_excess(x, t, amplitude, k, omega, diameter, freeboard):
    """Independent overwash test of one disk following the surface at centre x: water at the edges
    x ± (D/2) cos Θ over the disk's plane, less the freeboard (Skene et al. 2015)."""
    slope = amplitude * k * np.cos(k * x - omega * t)
    half = 0.5 * diameter / np.sqrt(1 + slope**2)
    heave = amplitude * np.sin(k * x - omega * t)
    water = [amplitude * np.sin(k * (x + s * half) - omega * t) - (heave + slope * s * half) for s in (-1, 1)]
    return np.maximum(*water) - freeboard


def test_overwash_fraction_matches_the_criterion_on_the_trajectory(free_grid):
    """overwash_fraction is the share of the steady window with water above either disk's
    freeboard T − m/(ρ π R²) at an edge. Evaluated independently on the 200 Hz trajectory of the
    cases that never raft (where both freeboards are T − d), the fractions agree within 0.03 (the
    kernel samples 32 instants a period). Overwash needs short waves: none at λ/D = 12."""
    s = free_grid.summary
    traces = free_grid.trajectories
    checked = 0
    for label, row in s[s["n_rafting"] == 0].iterrows():
        trace = traces[(traces["case"] == label) & (traces["t"] >= row["steady_start"])]
        freeboard = row["thickness"] - row["mass"] / (row["water_density"] * math.pi * row["diameter"] ** 2 / 4)
        omega = 2 * math.pi * row["frequency"]
        excess = [_edge_excess(trace[x].to_numpy(), trace["t"].to_numpy(), row["amplitude"], row["wavenumber"], omega,
                               row["diameter"], freeboard) for x in ("X1", "X2")]
        fraction = np.mean((excess[0] > 0) | (excess[1] > 0))
        assert abs(fraction - row["overwash_fraction"]) < 0.03, (label, fraction, row["overwash_fraction"])
        checked += 1
    assert checked >= 8
    assert (s.loc[s["wavelength_over_D"] == 12, "overwash_fraction"] == 0).all()
    assert s["overwash_fraction"].max() > 0.4
    np.testing.assert_array_equal(s["overwash"], s["overwash_fraction"] > 0)


def test_overwash_damping_cuts_the_surge_of_overwashed_disks_only():
    """The option overwash_damping (off by default) removes that share of the wave's surge force
    while water is over a disk: the surge of an overwashed disk (λ/D = 2.7, a = 20 mm, no
    barriers) falls, while a long wave that never overwashes gives the same results with it on (the
    same steps, values equal but for rounding)."""
    base = floewarp.grid(amplitude=0.02, wavelength_over_D=[2.7, 12], edge_barrier=False, s0=0.2)
    off = floewarp.simulate(base).summary
    on = floewarp.simulate(base.assign(overwash_damping=0.5)).summary
    assert off.loc[0, "overwash_fraction"] > 0.2 and off.loc[1, "overwash_fraction"] == 0
    assert on.loc[0, "surge_amplitude_1"] < 0.9 * off.loc[0, "surge_amplitude_1"]
    # Switched on, the damping takes another right-hand side (two_disk_rhs, not plain_rhs), which
    # the CPU build contracts differently: the same steps, and the same values but for rounding.
    assert on.loc[1, "steps_accepted"] == off.loc[1, "steps_accepted"]
    for column in ("surge_amplitude_1", "relative_surge", "min_gap"):
        assert math.isclose(on.loc[1, column], off.loc[1, column], rel_tol=1e-9, abs_tol=1e-12), column


def _rafted_case(**changes):
    """Disks without barriers that start rafted by 0.1 m (s0 = −0.1), no drag: a long wave
    (λ/D = 12, a = 20 mm) and Eq. 15's scattering force M_s pulling them apart."""
    case = dict(wavelength_over_D=12.0, amplitude=0.02, edge_barrier=False, s0=-0.1, c_d=0.0, M_s=0.3, t_s=2.0,
                duration=30.0)
    case.update(changes)
    return floewarp.grid(**case)


def friction_threshold(row) -> float:
    """The friction μ* that holds a rafted pair of overlap L stuck (derivation in docs/rafting.md):
    stuck, the disks share one acceleration, so the friction must supply half the difference of
    their other forces, M_s + (m g / 2) (∂η/∂x(X1) − ∂η/∂x(X2)), at most M_s + m g a k sin(k ΔX / 2)
    for centres ΔX = D − L apart (moorings and dashpots pull alike on disks moving together);
    the rider's weight on the overlap gives μ N = μ m g L / D."""
    L = -row["s0"]
    k = row["wavenumber"]
    most = row["M_s"] + row["mass"] * GRAVITY * row["amplitude"] * k * math.sin(0.5 * k * (row["diameter"] - L))
    return most * row["diameter"] / (row["mass"] * GRAVITY * L)


def test_a_rafted_pair_stays_above_the_friction_threshold_and_separates_below():
    """Above the derived threshold μ* (×1.25) the pair stays rafted for the whole record and never
    slips (|V1 − V2| stays inside the 1e-3 m/s stick band); below it (×0.75) it slips and the
    scattering force separates it (the overlap returns to zero and rafted time stops)."""
    probe = floewarp.simulate(_rafted_case()).summary.iloc[0]
    threshold = friction_threshold(probe)
    assert 0.05 < threshold < 0.5
    stuck = floewarp.simulate(_rafted_case(raft_friction=1.25 * threshold), trajectories=True)
    summary = stuck.summary.iloc[0]
    assert summary["rafted"] and summary["raft_time_fraction"] == 1.0 and summary["status"] == "ok"
    trace = stuck.trajectories
    assert (trace["V1"] - trace["V2"]).abs().max() < STICK_SPEED
    np.testing.assert_allclose(trace["X2"] - trace["X1"], LAB_D - 0.1, atol=2e-3)
    slips = floewarp.simulate(_rafted_case(raft_friction=0.75 * threshold), trajectories=True)
    summary = slips.summary.iloc[0]
    assert summary["raft_time_fraction"] < 0.5 and summary["friction_dissipation"] > 0
    assert (slips.trajectories["X2"] - slips.trajectories["X1"]).iloc[-1] > LAB_D


def test_friction_work_equals_the_kinetic_energy_lost():
    """Energy books: a rafted pair in still water (a = 0, no mooring, no drag) closing at 0.1 m/s
    comes to rest against its friction; the friction work booked, friction_dissipation, equals the
    kinetic energy ½ m (1 + c_m) (V1² + V2²) lost, within 0.5 %."""
    cases = _rafted_case(amplitude=0.0, M_s=0.0, K=0.0, C=0.0, initial_velocity_1=0.05, initial_velocity_2=-0.05,
                         duration=5.0)
    result = floewarp.simulate(cases, trajectories=True)
    summary = result.summary.iloc[0]
    end = result.trajectories.iloc[-1]
    inertia = LAB_MASS * (1 + summary["c_m"])
    lost = 0.5 * inertia * (0.05**2 + 0.05**2) - 0.5 * inertia * (end["V1"] ** 2 + end["V2"] ** 2)
    assert lost > 0.9 * 0.5 * inertia * 0.005
    assert summary["friction_dissipation"] == pytest.approx(lost, rel=5e-3)
    assert summary["collision_dissipation"] == 0


def test_collision_dissipation_is_the_kinetic_energy_the_impulses_take():
    """Energy books of a collision: two disks in still water (no mooring, no drag) closing at
    0.1 m/s with ε = 0.5 lose ¼ m (1 − ε²) ΔV² of kinetic energy, which collision_dissipation books."""
    cases = floewarp.grid(amplitude=0.0, frequency=1.0, K=0.0, C=0.0, c_d=0.0, c_m=0.0, restitution=0.5,
                          initial_velocity_1=0.05, initial_velocity_2=-0.05, duration=2.0)
    result = floewarp.simulate(cases, trajectories=True)
    summary = result.summary.iloc[0]
    end = result.trajectories.iloc[-1]
    lost = 0.5 * LAB_MASS * (2 * 0.05**2) - 0.5 * LAB_MASS * (end["V1"] ** 2 + end["V2"] ** 2)
    assert summary["n_collisions"] == 1
    assert summary["collision_dissipation"] == pytest.approx(lost, rel=1e-9)
    assert summary["collision_dissipation"] == pytest.approx(0.25 * LAB_MASS * 0.75 * 0.1**2, rel=1e-9)


def test_rafted_pair_matches_the_scipy_reference():
    """floewarp's rafted pair (slope forcing, Karnopp friction, the pitched overlap) against the
    independent solve_ivp reference (tests/rafting_reference.py) just below the friction threshold
    (μ = 0.116 against μ* = 0.122: about 7 s of stick-slip before the scattering force parts the
    pair), and after it parts as two free disks until they touch again: the positions agree within
    1e-6 m over the whole rafted span and the free flight after it (measured 8e-9 m; a parting
    placed a few ms late gives 1e-4 m), the pair parts within 0.05 s of the reference's time, and
    the friction work agrees within 1e-4."""
    cases = _rafted_case(raft_friction=0.116, duration=20.0)
    result = floewarp.simulate(cases, trajectories=True, sample_rate=100.0, rtol=1e-9, atol=1e-11)
    row = result.summary.iloc[0]
    case = {name: float(row[name]) for name in ("frequency", "amplitude", "t_s", "beta", "depth", "diameter", "mass",
                                                "c_m", "c_d", "K", "C", "M_s", "kappa", "t_m", "s0", "raft_friction",
                                                "duration", "water_density", "gravity")}
    trace = result.trajectories
    reference = rafted_pair(case, trace["t"].to_numpy())
    assert reference["raft_end"] is not None and 5 < reference["raft_end"] < 15
    n = len(reference["t"])
    assert reference["t"][-1] > reference["raft_end"] + 1.0  # a second of free flight compared
    np.testing.assert_allclose(trace[["X1", "X2"]].to_numpy()[:n], reference["y"][:, :2], atol=1e-6)
    slip = np.abs(reference["y"][:, 2] - reference["y"][:, 3])
    assert 0.2 < np.mean(slip < STICK_SPEED) < 0.9  # both sticking and slipping were exercised
    gap = (trace["X2"] - trace["X1"]).to_numpy()
    # floewarp's overlap ends where the pitched gap turns positive: the first sample past it.
    floewarp_end = trace["t"].to_numpy()[np.argmax(gap > LAB_D + 1e-3)]
    assert abs(floewarp_end - reference["raft_end"]) < 0.05
    assert row["friction_dissipation"] == pytest.approx(reference["work"], rel=1e-4)


def test_potential_heave_and_pitch_follow_the_surface_in_long_waves():
    """Under the potential forcing the disks are posed by their heave and pitch RAOs
    (floe_pose). In long waves (kD = 0.52) a disk follows the surface: heave ≈ η (H_s ≈ 1) and its
    tilt tan Θ = −ψ ≈ ∂η/∂x = a k cos θ (P_c ≈ −k), within 2 %: the slope forcing's pose."""
    k = 2 * math.pi / 4.8
    omega = math.sqrt(GRAVITY * k * math.tanh(k * 0.83))
    hydro = disk_hydrodynamics(k, omega, 0.83, LAB_D, LAB_MASS, 0.015, 1000.0, GRAVITY, 0.32, 0.5)
    heave_sin, heave_cos = excitation_sin_cos(hydro["heave_rao"])
    pitch_sin, pitch_cos = excitation_sin_cos(hydro["pitch_rao"])
    assert heave_sin == pytest.approx(1.0, abs=0.02) and abs(heave_cos) < 0.02
    assert -pitch_cos == pytest.approx(k, rel=0.02) and abs(pitch_sin) < 0.02 * k


def test_potential_forcing_rafts_and_overwashes_like_slope_in_long_waves():
    """The potential forcing's pose gives the slope forcing's classification where the two poses
    agree (long waves, nothing rafts) and also finds overwash in short waves."""
    cases = floewarp.grid(amplitude=0.04, wavelength_over_D=[2.7, 12], edge_barrier=False, forcing="potential")
    summary = floewarp.simulate(cases).summary
    assert summary.loc[1, "n_rafting"] == 0 and summary.loc[1, "overwash_fraction"] == 0
    assert summary.loc[0, "overwash_fraction"] > 0
    assert (summary["status"] == "ok").all()


@pytest.mark.parametrize("changes, words", [
    (dict(edge_barrier="maybe"), ["edge_barrier", "True or False"]),
    (dict(s0=-0.1), ["s0", "edge barriers"]),
    (dict(s0=-0.5, edge_barrier=False), ["s0", "diameter"]),
    (dict(mass=1.2, ice_density=900.0), ["mass", "ice_density", "1 %"]),
    (dict(ice_density=1200.0, edge_barrier=False), ["ice_density", "float"]),
    (dict(raft_friction=3.0), ["raft_friction", "[0, 2]"]),
    (dict(overwash_damping=1.5), ["overwash_damping", "[0, 1]"]),
])
def test_bad_rafting_inputs_are_refused_naming_the_column(changes, words):
    """Bad rafting inputs raise before anything runs, naming the column and its allowed range."""
    cases = pd.DataFrame({name: [value] for name, value in changes.items()})
    with pytest.raises(ValueError) as error:
        floewarp.validate_cases(cases)
    for word in words:
        assert word in str(error.value)


def test_ice_density_or_mass_either_is_given():
    """The mass is primary; ice_density, given alone, sets it (m = ρ_ice π R² T), and the
    completed table always holds both, consistent."""
    complete = floewarp.validate_cases(pd.DataFrame({"ice_density": [636.0], "thickness": [0.015]}))
    assert complete["mass"].iloc[0] == pytest.approx(636.0 * math.pi * 0.04 * 0.015)
    complete = floewarp.validate_cases(pd.DataFrame({"mass": [1.2]}))
    assert complete["ice_density"].iloc[0] == pytest.approx(1.2 / (math.pi * 0.04 * 0.015))


# ---- Chains ---------------------------------------------------------------------------------------

def test_chains_with_barriers_agree_with_the_bits_before_rafting():
    """Chains of floes with barriers (the default) give what they gave before rafting existed
    (tests/data/chain_bits.json, commit 56f8a53), and none rafts. They were bit-identical until the
    CPU builds contracted multiply-adds (``kernels/build_options.py``). The JONSWAP, moored and
    soft-contact chains keep the same collision, contact and impact counts, and every float within
    1e-4 relative (1e-8 absolute; measured: 3e-5 in the JONSWAP chain's V_col, rounding in the
    moored and soft chains), but the energy residual, a fraction of the largest energy flow, within
    1e-6 of that flow. The periodic chain of 24
    floes in a steep 1.3 Hz wave is chaotic (its collision sequence follows the last bit, as between CPU and GPU,
    docs/speed.md): its counts, V_col and rates within 10 % and its books still closing."""
    from floewarp.chains import simulate_chains

    bits = json.loads((DATA / "chain_bits.json").read_text())
    summary = simulate_chains(pd.DataFrame(bits["chains"]).set_index("label"), dt=1e-3).summary
    regular = summary.index != "periodic"
    counts = ("collisions", "contact_events", "impacts")
    for column, values in bits["summary"].items():
        before = np.array([float.fromhex(v) for v in values])
        now = summary[column].to_numpy(dtype=float)
        if column in counts:
            np.testing.assert_array_equal(now[regular], before[regular], err_msg=column)
        elif column == "energy_residual":
            # A difference of the books over the largest of them: rounding moves it on the books' scale,
            # not its own (3e-8 of the books, 9e-4 of a residual of 3e-5, on a trial change of waves.sin_cos, not kept).
            np.testing.assert_allclose(now[regular], before[regular], rtol=0.0, atol=1e-6, err_msg=column)
        else:
            np.testing.assert_allclose(now[regular], before[regular], rtol=1e-4, atol=1e-8, err_msg=column)
        if column in counts + ("v_col_mean", "dissipated_energy", "contact_time_fraction", "wave_power_rate"):
            np.testing.assert_allclose(now[~regular], before[~regular], rtol=0.1, err_msg=column)
    assert abs(summary.loc["periodic", "energy_residual"]) < 1e-3
    assert (summary["rafting_events"] == 0).all() and (summary["raft_time_fraction"] == 0).all()


@pytest.fixture(scope="module")
def rafting_chains():
    """Periodic chains of 24 lab floes without barriers: a short steep wave (1.3 Hz, 40 mm) that
    rafts them, and a long gentle one (0.5 Hz, 20 mm) that does not."""
    from floewarp.chains import simulate_chains

    chains = pd.DataFrame({"floe_count": 24, "diameter": 0.4, "thickness": 0.015, "frequency": [1.3, 0.5],
                           "amplitude": [0.04, 0.02], "edge_barrier": False, "duration": 8.0, "boundary": "periodic"},
                          index=["steep", "gentle"])
    return simulate_chains(chains, dt=1e-3).summary


def test_chains_raft_in_steep_short_waves_and_their_energy_books_close(rafting_chains):
    """Chains classify each new contact by the two-disk edge test: without barriers the steep short
    wave rafts pairs (rafting events, counted as contact events and collisions, and rafted time),
    the long gentle one does not. A rafted pair's friction impulses are booked with the contacts'
    dissipation: the chain's energy books (wave power against dissipation, drag, moorings and the
    floes' energy gain) still close within 1e-3, with no contact left unresolved."""
    steep, gentle = rafting_chains.loc["steep"], rafting_chains.loc["gentle"]
    assert steep["rafting_events"] > 10 and 0 < steep["raft_time_fraction"] < 1
    assert steep["rafting_events"] <= steep["contact_events"]
    assert gentle["rafting_events"] == 0 and gentle["raft_time_fraction"] == 0
    assert (rafting_chains["status"] == "ok").all() and (rafting_chains["unresolved_contacts"] == 0).all()
    assert abs(steep["energy_residual"]) < 1e-3
    assert steep["dissipated_energy"] > 0


def test_chain_overwash_matches_the_criterion_on_held_floes():
    """Overwash in chains is the two-disk criterion on the floes' surface pose: for floes held in
    place (held = 1) under a short regular wave, the overwashed share of the samples (16 a period,
    from t = 0) agrees within 0.03 (the kernel poses a held floe's pitched edges from its free
    flight's end) with an independent evaluation at the same instants, every
    floe is overwashed (measured: 0.5417 both), and a 1 m barrier keeps the water off."""
    from floewarp.chains import simulate_chains

    chains = pd.DataFrame({"floe_count": 8, "diameter": 0.4, "thickness": 0.015, "frequency": 1.3, "amplitude": 0.02,
                           "edge_barrier": [False, True], "barrier_height": [0.05, 1.0], "held": 1, "duration": 4.0,
                           "boundary": "open", "t_s": 0.0}, index=["free", "barrier"])
    dt = 1e-3
    result = simulate_chains(chains, dt=dt, keep_floes=True)
    summary = result.summary
    row = summary.loc["free"]
    k = 2 * math.pi / row["peak_wavelength"]
    omega = 2 * math.pi * 1.3
    stride = max(round(1 / 1.3 / (16 * dt)), 1)
    times = np.arange(0, round(4.0 / dt), stride) * dt
    x = result.floes.loc[result.floes["chain"] == "free", "position"].to_numpy()
    density = row["ice_density"]
    freeboard = 0.015 * (1 - density / 1000.0)
    excess = np.array([_edge_excess(x, t, 0.02, k, omega, 0.4, freeboard) for t in times])
    expected = np.mean(excess > 0)
    assert 0.2 < expected < 0.8
    assert row["overwash_fraction"] == pytest.approx(expected, abs=0.03)
    assert row["overwashed_floes"] == 8
    assert summary.loc["barrier", "overwashed_floes"] == 0


def test_chain_rafting_inputs_are_checked():
    """Rafting needs hard contact; a flag column takes True/False (1/0, true/false, yes/no) only."""
    from floewarp.chains import validate_chains

    with pytest.raises(ValueError, match="hard contact only"):
        validate_chains(pd.DataFrame({"edge_barrier": [False], "contact": ["soft"]}))
    with pytest.raises(ValueError, match="edge_barrier"):
        validate_chains(pd.DataFrame({"edge_barrier": ["maybe"]}))


def test_a_rafted_pair_shifts_the_riders_weight_in_the_overwash_test():
    """While rafted with overlap L, the rider's weight on the floe beneath shifts the vertical
    balance: the lower disk's freeboard falls by d L / D and the rider's rises by as much. A pair
    stuck rafted (s0 = −0.1, μ = 2, disk 1 on top) under λ/D = 4, a = 20 mm: each disk's overwash
    fraction equals the criterion evaluated on the 200 Hz trajectory with its loaded freeboard
    within 0.03, and differs from the one with the unloaded freeboard T − d by more than 0.05
    (the rider less often, the floe beneath more often)."""
    cases = _rafted_case(wavelength_over_D=4.0, M_s=0.0, raft_friction=2.0)
    result = floewarp.simulate(cases, trajectories=True, sample_rate=200.0)
    row = result.summary.iloc[0]
    assert row["raft_time_fraction"] == 1.0
    trace = result.trajectories[result.trajectories["t"] >= row["steady_start"]]
    t = trace["t"].to_numpy()
    x1, x2 = trace["X1"].to_numpy(), trace["X2"].to_numpy()
    k, omega, a, D = row["wavenumber"], 2 * math.pi * row["frequency"], row["amplitude"], row["diameter"]
    draft = row["mass"] / (row["water_density"] * math.pi * D**2 / 4)
    cos = [1 / np.sqrt(1 + (a * k * np.cos(k * x - omega * t)) ** 2) for x in (x1, x2)]
    overlap = 0.5 * D * (cos[0] + cos[1]) - (x2 - x1)
    shift = draft * np.clip(overlap / D, 0, 1)
    freeboard = row["thickness"] - draft
    for x, sign, column in ((x1, 1, "overwash_fraction_1"), (x2, -1, "overwash_fraction_2")):
        loaded = np.mean(_edge_excess(x, t, a, k, omega, D, freeboard + sign * shift) > 0)
        unloaded = np.mean(_edge_excess(x, t, a, k, omega, D, freeboard) > 0)
        assert sign * (unloaded - loaded) > 0.05, column
        assert row[column] == pytest.approx(loaded, abs=0.03), column
    assert row["overwash_fraction"] >= max(row["overwash_fraction_1"], row["overwash_fraction_2"])


def test_two_floe_moored_chain_rafts_like_the_two_disk_engine():
    """A 2-floe moored chain is the two-disk model (test_chains.py); without barriers it classifies
    the same contacts as rafting and its rafted pair, stepped by friction impulses, spends the same
    share of the steady window rafted: equal collision and rafting counts, raft_time_fraction
    within 0.02, on seven lab waves (λ/D 1.7–3.2, a 20–40 mm) that raft from 1 to 81 times."""
    from floewarp.chains import simulate_chains

    waves = [(1.7, 0.02), (1.7, 0.04), (2.0, 0.04), (2.4, 0.04), (2.7, 0.02), (2.7, 0.04), (3.2, 0.04)]
    cases = pd.concat([floewarp.grid(wavelength_over_D=lam, amplitude=a, edge_barrier=False) for lam, a in waves],
                      ignore_index=True)
    disks = floewarp.simulate(cases).summary
    density = LAB_MASS / (math.pi * 0.2**2 * 0.015)
    chains = pd.DataFrame({"floe_count": 2, "boundary": "moored", "frequency": disks["frequency"],
                           "amplitude": disks["amplitude"], "concentration": 0.4 / 0.42, "ice_density": density,
                           "edge_barrier": False, "average_start": disks["steady_start"]}, index=disks.index)
    chain = simulate_chains(chains).summary
    assert (chain["status"] == "ok").all() and (disks["status"] == "ok").all()
    np.testing.assert_array_equal(chain["collisions"], disks["n_collisions"])
    np.testing.assert_array_equal(chain["rafting_events"], disks["n_rafting"])
    assert disks["n_rafting"].min() >= 1 and disks["n_rafting"].max() >= 50
    np.testing.assert_allclose(chain["raft_time_fraction"], disks["raft_time_fraction"], atol=0.02)


def test_flags_from_files_take_words():
    """A flag column read from CSV or TOML may hold words: true/false, yes/no, 1/0, any case."""
    complete = floewarp.validate_cases(pd.DataFrame({"edge_barrier": ["false", "No", "TRUE", "1", 0]}))
    assert complete["edge_barrier"].tolist() == [False, False, True, True, False]


def test_regime_map_marks_rafted_and_overwashed_cells():
    """The sweep's regime map marks the cells where most replicates rafted (p_rafted > 0.5) and
    where most were overwashed, one marker per such cell; none for cells with barriers."""
    from matplotlib.figure import Figure

    from floewarp.figures import raft_overwash_overlay

    cells = pd.DataFrame({"a_over_s0": [1.0, 1.0, 2.0, 2.0], "wavelength_over_D": [2.0, 8.0, 2.0, 8.0],
                          "p_rafted": [0.75, 0.0, 1.0, 0.25], "p_overwash": [1.0, 0.0, 1.0, 1.0]})
    ax = Figure().subplots()
    raft_overwash_overlay(ax, cells, np.array([2.0, 8.0]), np.array([1.0, 2.0]))
    marks = {c.get_label(): c.get_offsets().data.tolist() for c in ax.collections}
    assert sorted(map(tuple, marks["most replicates rafted"])) == [(2.0, 1.0), (2.0, 2.0)]
    assert sorted(map(tuple, marks["most replicates overwashed"])) == [(2.0, 1.0), (2.0, 2.0), (8.0, 2.0)]
    empty = Figure().subplots()
    raft_overwash_overlay(empty, cells.assign(p_rafted=0.0, p_overwash=0.0), np.array([2.0, 8.0]), np.array([1.0, 2.0]))
    assert not empty.collections


def test_overwash_clock_is_skipped_only_where_no_water_can_reach_an_edge(free_grid):
    """The kernel skips the overwash clock where ``overwash_possible``'s bounds on the water over an
    edge stay below the lowest freeboard: the general one, â (1 + |H|) + tan Θ_max D/2, and, for a
    pose that follows the surface (the slope forcing), the surface's curvature over a half
    diameter, â k² D²/8. Both hold on every 200 Hz sample of the lab grid's trajectories (slope
    forcing, the water height over each edge evaluated independently, the curvature bound reached
    within a factor of two); with the paper's 50 mm barriers only the steep short wave the paper
    left out (1.5 Hz, 40 mm) keeps its clock, and skipped cases report an overwash fraction of
    exactly 0."""
    from floewarp.engine import overwash_possible, potential_forcing
    from floewarp.cases import validate_cases, wave_quantities

    s = free_grid.summary
    traces = free_grid.trajectories
    complete = validate_cases(s[[c for c in floewarp.INPUT_COLUMNS if c in s.columns and c != "frequency"]])
    waves = wave_quantities(complete)
    amplitude, diameter, k = complete["amplitude"].to_numpy(), complete["diameter"].to_numpy(), waves["wavenumber"]
    general = amplitude * (2 + k * diameter / 2)
    curvature = amplitude * k ** 2 * diameter ** 2 / 8
    highest = []
    for (label, row), limit in zip(s.iterrows(), np.minimum(general, curvature)):
        trace = traces[traces["case"] == label]
        omega = 2 * math.pi * row["frequency"]
        for x in ("X1", "X2"):
            water = _edge_excess(trace[x].to_numpy(), trace["t"].to_numpy(), row["amplitude"], row["wavenumber"],
                                 omega, row["diameter"], 0.0)
            assert water.max() <= limit + 1e-12
            highest.append(water.max() / limit)
    assert max(highest) > 0.5  # the curvature bound is close, not merely safe
    def clock_runs(cases):
        complete = validate_cases(cases)
        waves = wave_quantities(complete)
        return overwash_possible(complete, waves, potential_forcing(complete, waves))

    barrier = paper_cases()
    assert not clock_runs(barrier).any()
    assert clock_runs(floewarp.grid(frequency=[1.5], amplitude=0.04)).all()
    assert (floewarp.simulate(barrier).summary["overwash_fraction"] == 0).all()


def test_with_barriers_only_the_test_the_paper_left_out_is_overwashed(paper_result):
    """With the paper's 50 mm barriers, water must rise over the barrier: none of the 22 analysed
    conditions is overwashed, nor 1.4 Hz at 40 mm, but 1.5 Hz at 40 mm is, the test the paper did
    not analyse for "wave spilling over the edge barrier" (Sec. II A)."""
    assert (paper_result.summary["overwash_fraction"] == 0).all()
    steep = floewarp.simulate(floewarp.grid(frequency=[1.4, 1.5], amplitude=0.04)).summary
    assert steep.loc[0, "overwash_fraction"] == 0 and steep.loc[1, "overwash_fraction"] > 0.1
