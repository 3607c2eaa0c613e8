"""Floe chains: agreement with the two-disk engine, conservation laws, Newton's cradle,
interpenetration, periodic wrap-around, layout independence, determinism, bad input."""

import numpy as np
import pandas as pd
import pytest
from scipy.optimize import brentq

import floewarp
from floewarp.chains import simulate_chains, validate_chains
from floewarp.paper import paper_cases
from chain_reference import rk4_step
from floewarp.sea import SEA_STREAM, jonswap_components

LAB_DENSITY = 1.2 / (np.pi * 0.2**2 * 0.015)  # the paper's 1.2 kg disks


def _free(**columns):
    """Unforced, unmoored, drag-free chains: a regular sea of zero amplitude. The floes are 60 mm
    thick, so that the masses of these tests (up to 3 kg on 0.4 m) float (up to 7.5 kg would)."""
    base = dict(amplitude=0.0, c_d=0.0, t_s=0.0, boundary="open", duration=2.0, thickness=0.06)
    base.update(columns)
    return pd.DataFrame([base])


def test_two_floe_moored_chain_reproduces_the_two_disk_engine():
    """A 2-floe chain with both (end) floes moored is the paper's two-disk model: on the 22 paper
    conditions it gives the same collision count, regime, and V_col within 1 %."""
    cases = paper_cases()
    chains = pd.DataFrame({"floe_count": 2, "boundary": "moored", "frequency": cases["frequency"],
                           "amplitude": cases["amplitude"], "c_d": cases["c_d"], "concentration": 0.4 / 0.42,
                           "ice_density": LAB_DENSITY}, index=cases.index)
    chain = simulate_chains(chains).summary
    disks = floewarp.simulate(cases).summary
    assert (chain["status"] == "ok").all() and (disks["status"] == "ok").all()
    np.testing.assert_array_equal(chain["collisions"], disks["n_collisions"])
    collided = disks["n_collisions"] > 0
    np.testing.assert_allclose(chain.loc[collided, "v_col_mean"], disks.loc[collided, "v_col_mean"], rtol=0.01)


def test_short_chain_matches_an_independent_scipy_reference():
    """Four floes of unequal size (D = 0.3–0.5 m, lab density and thickness) in an open chain under a
    1 Hz, 30 mm wave with its transient envelope, drag, a drift force and ε = 0.8, against a float64
    scipy reference written from the equations (tests/chain_reference.py: Eq. 5 per floe, pitched
    edges, Eq. 11 for unequal masses, exact events). At dt = 0.25 ms the same collisions happen on
    the same pairs in the same order, each within 1 ms, with V_col (Eq. 13) within 1 %. A missing
    pitch correction moves the contacts by ~10 ms; a wrong mass in the impulse changes V_col."""
    from chain_reference import chain_reference

    diameter = np.array([0.3, 0.4, 0.5, 0.35])
    mass = 636.0 * np.pi * diameter**2 / 4 * 0.015
    position = np.concatenate([[0.0], np.cumsum(diameter[:-1] / 2 + diameter[1:] / 2 + 0.03)])
    floes = pd.DataFrame({"chain": "c", "position": position, "diameter": diameter, "mass": mass, "velocity": 0.0})
    inputs = dict(frequency=1.0, amplitude=0.03, c_d=0.01, restitution=0.8, M_d=0.002, t_s=2.0, duration=10.0)
    chains = pd.DataFrame([dict(floe_count=4, boundary="open", concentration=0.9, **inputs)], index=["c"])
    result = simulate_chains(chains, floes=floes, event_capacity=100, keep_floes=True, dt=2.5e-4)
    assert result.summary["status"].iloc[0] == "ok"
    reference = chain_reference(position, diameter, mass, np.zeros(4), **inputs)
    expected = pd.DataFrame(reference["events"], columns=["t", "pair", "v_back", "v_front"])
    events = result.events
    assert len(expected) >= 5
    assert list(events["pair"]) == list(expected["pair"])
    np.testing.assert_allclose(events["t"], expected["t"], rtol=0, atol=1e-3)
    np.testing.assert_allclose(events["v_col"], 0.5 * (expected["v_back"] - expected["v_front"]), rtol=1e-2)
    np.testing.assert_allclose(result.floes["position"], reference["x"], rtol=0, atol=5e-3)


def _floes(velocities, gaps, diameter=0.4, mass=1.0):
    n = len(velocities)
    position = np.concatenate([[0.0], np.cumsum(np.full(n - 1, diameter) + np.asarray(gaps))])
    return pd.DataFrame({"chain": 0, "position": position, "diameter": diameter, "mass": mass, "velocity": velocities})


def test_momentum_is_conserved_exactly_through_collisions():
    """Unforced chain of unequal masses and inelastic contacts: total momentum is unchanged by the
    collisions (to round-off), and many collisions happened."""
    rng = np.random.default_rng(3)
    n = 12
    floes = _floes(rng.uniform(-0.3, 0.3, n), rng.uniform(0.001, 0.05, n - 1))
    floes["mass"] = rng.uniform(0.5, 3.0, n)
    chains = _free(floe_count=n, restitution=0.6)
    result = simulate_chains(chains, floes=floes, keep_floes=True, dt=1e-3)
    assert result.summary["collisions"].iloc[0] >= 10
    assert result.summary["status"].iloc[0] == "ok"
    before = np.sum(floes["mass"] * floes["velocity"])
    after = np.sum(result.floes["mass"] * result.floes["velocity"])
    np.testing.assert_allclose(after, before, rtol=0, atol=1e-12)


def test_unforced_elastic_chain_conserves_energy():
    """Unforced elastic chain (ε = 1): kinetic energy is unchanged by the collisions."""
    rng = np.random.default_rng(4)
    n = 10
    floes = _floes(rng.uniform(-0.3, 0.3, n), rng.uniform(0.001, 0.05, n - 1))
    floes["mass"] = rng.uniform(0.5, 3.0, n)
    result = simulate_chains(_free(floe_count=n), floes=floes, keep_floes=True, dt=1e-3)
    assert result.summary["collisions"].iloc[0] >= 10
    assert result.summary["status"].iloc[0] == "ok"
    energy = lambda table: 0.5 * np.sum(table["mass"] * table["velocity"] ** 2)  # noqa: E731
    np.testing.assert_allclose(energy(result.floes), energy(floes), rtol=1e-12)
    assert result.summary["dissipated_energy"].iloc[0] == 0


def test_newtons_cradle_passes_the_velocity_to_the_last_floe():
    """Five equal elastic floes in contact, the first moving: the velocity ends on the last floe."""
    floes = _floes([0.2, 0, 0, 0, 0], [0.0] * 4)
    floes.loc[0, "position"] -= 0.01  # the striker starts 1 cm away
    result = simulate_chains(_free(floe_count=5),
                             floes=floes, keep_floes=True, contact_rounds=4, dt=1e-3)
    np.testing.assert_allclose(result.floes["velocity"], [0, 0, 0, 0, 0.2], atol=1e-12)
    assert result.summary["collisions"].iloc[0] == 4
    assert result.summary["unresolved_contacts"].iloc[0] == 0 and result.summary["status"].iloc[0] == "ok"


def test_clusters_the_passes_leave_are_solved_exactly():
    """A floe squeezed from both sides at once (three equal elastic floes in contact, the outer two
    closing): one round of even/odd passes leaves the middle pair approaching; the cluster solve
    settles it in the same step, so the run ends 'ok' with no unresolved contact, and it ends as the
    sequential elastic impulses must (v = −0.1, 0, +0.1 m/s: momentum and energy kept), whatever the
    number of rounds."""
    floes = _floes([0.1, 0.0, -0.1], [0.0, 0.0])
    for rounds in (1, 4):
        result = simulate_chains(_free(floe_count=3, duration=0.01), floes=floes, contact_rounds=rounds, dt=1e-3,
                                 keep_floes=True)
        summary = result.summary.iloc[0]
        assert summary["unresolved_contacts"] == 0 and summary["status"] == "ok"
        np.testing.assert_allclose(result.floes["velocity"], [-0.1, 0.0, 0.1], atol=1e-15)


@pytest.fixture(scope="module")
def forced_chains():
    return pd.DataFrame({
        "floe_count": [24, 31, 16], "frequency": [1.0, 1.3, 0.8], "amplitude": [0.03, 0.02, 0.04],
        "concentration": [0.9, 0.95, 0.85], "boundary": ["periodic", "periodic", "open"],
        "diameter_spread": [0.2, 0.1, 0.0], "restitution": [0.8, 1.0, 0.5], "duration": 20.0,
    }, index=["p24", "p31", "o16"])


def test_no_interpenetration_beyond_tolerance(forced_chains):
    """Forced chains with many collisions: no pair overlaps at a step end by more than 1 mm plus
    what pitching alone can do to the two chords (Eq. 9: D/2 (1 − cos Θ) each, with tan Θ ≤ a k)."""
    summary = simulate_chains(forced_chains).summary
    assert (summary["collisions"] > 20).all()
    assert (summary["status"] == "ok").all() and (summary["unresolved_contacts"] == 0).all()
    k = floewarp.wavenumber_from_frequency(summary["frequency"].to_numpy(), summary["depth"].to_numpy())
    slope = summary["amplitude"] * k
    pitch = summary["diameter"] * (1 + summary["diameter_spread"]) * (1 - 1 / np.sqrt(1 + slope**2))
    assert (summary["max_overlap"] < 1e-3 + pitch).all(), (summary["max_overlap"], pitch)


def test_periodic_wrap_around_collides_through_the_boundary():
    """Periodic chain of 3: the last floe moving down-wave hits the first floe's image through the
    wrap-around pair (pair index 2), conserving momentum and energy."""
    floes = _floes([0.0, 0.0, 0.1], [0.02, 0.02])
    chains = _free(floe_count=3, boundary="periodic", concentration=1.2 / 1.26)
    result = simulate_chains(chains, floes=floes, keep_floes=True, event_capacity=8, dt=1e-3)
    events = result.events
    assert result.summary["status"].iloc[0] == "ok"
    # The moving floe passes its velocity on round the ring: wrap pair 2, then 0, then 1, ...
    assert list(events["pair"].iloc[:3]) == [2, 0, 1]
    np.testing.assert_allclose(result.floes["velocity"].sum(), 0.1, atol=1e-12)
    np.testing.assert_allclose(np.sum(result.floes["velocity"] ** 2), 0.01, rtol=1e-12)


def test_an_odd_ring_has_no_first_floe():
    """A periodic ring has no preferred floe: five unequal floes with inelastic contacts (ε = 0.5),
    the last closing on the first through the wrap-around pair, give the same physics as the same
    ring numbered from that last floe, where the same contact is an ordinary pair (pair 0). Final
    velocities and positions (on the ring), collisions, the energy dissipated and the largest
    overlap agree to rounding (1e-9: the two rings' positions differ by a ring's length, so their
    roundings do; without the pass below they part by 1-2 µm and 91 µs). An odd ring's wrap-around pair shares a floe with pair 0, so
    it has a contact pass of its own (pass 2); without it, the contact falls to the cluster solve,
    which settles it differently."""
    gaps = [0.03, 0.05, 0.02, 0.04]
    wrap_gap = 0.01
    diameter = 0.4
    floes = _floes([0.01, -0.02, 0.0, 0.015, 0.12], gaps, diameter=diameter)
    floes["mass"] = [1.0, 1.4, 0.8, 1.2, 0.9]
    length = 5 * diameter + sum(gaps) + wrap_gap
    # Given floes, a ring closes one gap of D (1/c − 1) past its last floe (floewarp.chains).
    chains = _free(floe_count=5, boundary="periodic", concentration=diameter / (diameter + wrap_gap), restitution=0.5,
                   duration=1.5)
    order = [4, 0, 1, 2, 3]  # the same ring, numbered from its last floe
    turned = floes.iloc[order].reset_index(drop=True)
    turned["position"] = np.concatenate([[0.0], floes["position"].to_numpy()[:4] + length - floes["position"].iloc[4]])
    first = simulate_chains(chains, floes=floes, keep_floes=True, event_capacity=16, dt=1e-3)
    second = simulate_chains(chains, floes=turned, keep_floes=True, event_capacity=16, dt=1e-3)
    assert list(first.events["pair"].iloc[:1]) == [4] and list(second.events["pair"].iloc[:1]) == [0]
    for result in (first, second):
        assert result.summary["status"].iloc[0] == "ok" and result.summary["unresolved_contacts"].iloc[0] == 0
    a, b = first.summary.iloc[0], second.summary.iloc[0]
    assert a["collisions"] == b["collisions"] >= 3
    np.testing.assert_allclose(first.events[["t", "v_col"]], second.events[["t", "v_col"]], rtol=1e-9, atol=1e-12)
    for column in ("dissipated_energy", "max_overlap"):
        np.testing.assert_allclose(a[column], b[column], rtol=1e-9, atol=1e-12, err_msg=column)
    np.testing.assert_allclose(first.floes["velocity"].to_numpy()[order], second.floes["velocity"], rtol=0, atol=1e-9)
    on_ring = lambda x: np.mod(x - x[0], length)  # noqa: E731 -- positions from the first floe, round the ring
    np.testing.assert_allclose(on_ring(first.floes["position"].to_numpy()[order]),
                               on_ring(second.floes["position"].to_numpy()), rtol=0, atol=1e-9)


def test_results_do_not_depend_on_layout_and_repeat_bit_for_bit(forced_chains):
    """Chains laid out in another order give the same per-chain results; reruns are bit-identical."""
    first = simulate_chains(forced_chains).summary
    again = simulate_chains(forced_chains).summary
    assert (first["status"] == "ok").all()
    pd.testing.assert_frame_equal(first, again, check_exact=True)
    reordered = simulate_chains(forced_chains.iloc[::-1]).summary.loc[first.index]
    pd.testing.assert_frame_equal(first, reordered, check_exact=True)


@pytest.mark.parametrize("dt", [1e-3, 1e-2])
def test_free_floe_under_jonswap_sea_matches_a_numpy_rk4_of_eq5(dt):
    """A lone floe under an attenuated 24-component JONSWAP sea with the transient envelope follows
    Eq. 5 (slope sliding plus quadratic drag, added mass) summed over the components, integrated by
    the same fixed-step RK4 in plain numpy float64 with direct sin/cos at every stage. The engine
    sums the components once per step and reaches the later stages by a series in the in-step
    phase shift (dt = 1 ms), or falls back to direct sums where the shift is too large (10 ms);
    both agree with the reference to 1e-11 m in position and 1e-10 m/s in velocity after 20 s."""
    chain = pd.DataFrame({"floe_count": [1], "boundary": "open", "sea": "jonswap", "hs": 0.05, "tp": 1.0,
                          "components": 24, "attenuation": 0.02, "t_s": 2.0, "beta": 2.0, "c_d": 0.05,
                          "duration": 20.0}, index=["lone"])
    result = simulate_chains(chain, dt=dt, keep_floes=True)
    assert result.summary["status"].iloc[0] == "ok"
    row = validate_chains(chain).iloc[0]
    amplitude, wavenumber, omega, phase = jonswap_components(
        row["hs"], row["tp"], row["gamma"], int(row["components"]), row["depth"], row["gravity"],
        np.random.default_rng([int(row["seed"]), 11]))
    coth = 1 / np.tanh(wavenumber * row["depth"])
    area = np.pi * row["diameter"] ** 2 / 4
    mass = row["ice_density"] * area * row["thickness"]

    def acceleration(t, x, v):
        envelope = 1.0 if t >= row["t_s"] else (t / row["t_s"]) ** row["beta"]
        scale = envelope * np.exp(-row["attenuation"] * x)
        theta = wavenumber * x - omega * t + phase
        slope = scale * np.sum(amplitude * wavenumber * np.cos(theta))
        relative = scale * np.sum(omega * amplitude * coth * np.sin(theta)) - v
        force = -mass * row["gravity"] * slope + row["water_density"] * row["c_d"] * area * abs(relative) * relative
        return force / (mass * (1 + row["c_m"]))

    x, v = 0.0, 0.0
    for n in range(int(round(row["duration"] / dt))):
        x, v = rk4_step(acceleration, n * dt, x, v, dt)
    assert abs(x) > 1e-3  # the floe did move
    np.testing.assert_allclose(result.floes["position"].iloc[0], x, rtol=0, atol=1e-11)
    np.testing.assert_allclose(result.floes["velocity"].iloc[0], v, rtol=0, atol=1e-10)


def test_contact_passes_skip_only_pairs_they_could_not_change():
    """The contact passes visit only marked regions (pairs overlapping while approaching after the
    free flight, and neighbours of resolved pairs). Visiting every pair instead gives the same
    bits: summary, final floe states and event log, over hard, soft, periodic, open, moored and
    JONSWAP chains, including chains longer than a CPU thread's run of floes, whose pairs across
    two runs are classified by a separate kernel; and any run length (1 floe per thread, as on a
    GPU, or 7) gives the same bits too."""
    chains = pd.DataFrame({
        "floe_count": [600, 300, 40, 7], "boundary": ["periodic", "open", "periodic", "moored"],
        "contact": ["hard", "hard", "soft", "hard"], "sea": ["regular", "jonswap", "regular", "regular"],
        "hs": 0.04, "tp": 1.0, "components": 8, "concentration": [0.9, 0.95, 0.97, 0.9],
        "diameter_spread": [0.0, 0.3, 0.1, 0.0], "restitution": [0.8, 0.5, 1.0, 0.6], "amplitude": 0.03,
        "t_s": 0.5, "duration": 4.0,
    }, index=["long", "jonswap", "soft", "moored"])
    skipping = simulate_chains(chains, event_capacity=500, keep_floes=True)
    visiting = simulate_chains(chains, event_capacity=500, keep_floes=True, visit_every_pair=True)
    assert skipping.summary.loc[["long", "jonswap", "soft"], "collisions"].min() > 10
    # The event log holds 500 rows per chain, so the two busiest chains overflow it (reported).
    assert list(skipping.summary["status"]) == ["event_overflow", "event_overflow", "ok", "ok"]
    pd.testing.assert_frame_equal(skipping.summary, visiting.summary, check_exact=True)
    pd.testing.assert_frame_equal(skipping.floes, visiting.floes, check_exact=True)
    pd.testing.assert_frame_equal(skipping.events, visiting.events, check_exact=True)
    # The GPU's layout (one floe per thread, every pair classified by detect_contacts) and an odd
    # run length give the same bits on the CPU.
    for run in (1, 7):
        other = simulate_chains(chains, event_capacity=500, keep_floes=True, floes_per_thread=run)
        pd.testing.assert_frame_equal(skipping.summary, other.summary, check_exact=True)
        pd.testing.assert_frame_equal(skipping.floes, other.floes, check_exact=True)
        pd.testing.assert_frame_equal(skipping.events, other.events, check_exact=True)


def test_jonswap_sea_statistics_and_attenuation():
    """A JONSWAP sea: components carry the requested Hs (4 sqrt(m0)) on the finite-depth dispersion
    relation. A dense field chain under it: every contact resolved ('ok'); the logged collisions'
    energy, ½ μ (1 − ε²) (v_back − v_front)² each (Eq. 11), is part of the dissipation (plastic
    contacts and a cluster's later impulses are not logged); the dissipation rate is the energy per
    unit time and area (span × mean diameter); the wave energy flux is Σ ½ ρ g a_m² c_g,m with c_g
    from linear theory (recomputed here with scipy's root finder); the implied attenuation is
    α = ε_d / (2 F); and the energy closes: the work of the sea on the floes equals what
    collisions, drag and moorings dissipate, within 2 % over the 30 s run."""
    amplitude, k, omega, _ = jonswap_components(2.0, 8.0, 3.3, 64, 1000.0, 9.81, np.random.default_rng(0))
    np.testing.assert_allclose(4 * np.sqrt(np.sum(amplitude**2) / 2), 2.0, rtol=1e-12)
    np.testing.assert_allclose(omega**2, 9.81 * k * np.tanh(k * 1000.0), rtol=1e-12)
    chains = pd.DataFrame({"sea": "jonswap", "hs": 1.0, "tp": 8.0, "depth": 100.0, "diameter": 2.0, "thickness": 0.1,
                           "ice_density": 917.0, "floe_count": 40, "concentration": 0.9, "restitution": 0.5,
                           "boundary": "open", "c_d": 0.01, "duration": 30.0, "components": 32}, index=["field"])
    result = simulate_chains(chains, dt=0.01, event_capacity=20000, keep_floes=True)
    summary = result.summary.iloc[0]
    assert summary["collisions"] > 0 and summary["dissipation_rate"] > 0
    assert summary["status"] == "ok" and summary["unresolved_contacts"] == 0
    events, floes = result.events, result.floes
    assert len(events) == summary["collisions"]
    mass = floes["mass"].to_numpy()
    back, front = mass[events["pair"]], mass[events["pair"] + 1]
    # Energies of the floes' inertia m (1 + c_m) (Eq. 5), c_m = 0.1.
    logged = np.sum(0.5 * 1.1 * back * front / (back + front) * (1 - 0.5**2) * (events["v_back"] - events["v_front"]) ** 2)
    assert 0.3 * summary["dissipated_energy"] < logged <= summary["dissipated_energy"] * (1 + 1e-12)
    x, d = floes["position"].to_numpy(), floes["diameter"].to_numpy()
    area = ((x[-1] - x[0]) + 0.5 * (d[0] + d[-1])) * d.mean()
    rate = summary["dissipated_energy"] / (30.0 * area)
    np.testing.assert_allclose(summary["dissipation_rate"], rate, rtol=1e-10)
    a, _, w, _ = jonswap_components(1.0, 8.0, 3.3, 32, 100.0, 9.81, np.random.default_rng([0, SEA_STREAM]))
    wavenumber = np.array([brentq(lambda q: 9.81 * q * np.tanh(q * 100.0) - wm**2, 1e-8, 10.0, xtol=1e-15) for wm in w])
    group = 0.5 * w / wavenumber * (1 + 2 * wavenumber * 100.0 / np.sinh(2 * wavenumber * 100.0))
    flux = 0.5 * 1000.0 * 9.81 * np.sum(a**2 * group)
    np.testing.assert_allclose(summary["wave_energy_flux"], flux, rtol=1e-9)
    np.testing.assert_allclose(summary["attenuation_rate"], rate / (2 * flux), rtol=1e-9)
    # The floes start at rest, unmoored: what the sea gave them and they did not dissipate is their
    # kinetic energy at the end, ½ m (1 + c_m) V² from the floe table.
    losses = summary["dissipation_rate"] + summary["drag_loss_rate"] + summary["mooring_loss_rate"]
    kept = 0.5 * 1.1 * np.sum(mass * floes["velocity"] ** 2) / (30.0 * area)
    np.testing.assert_allclose(summary["wave_power_rate"], losses + kept, rtol=0.02)
    assert abs(summary["energy_residual"]) < 0.02


def test_hard_contact_dissipation_is_the_kinetic_energy_lost():
    """Two unforced floes of unequal mass (1 and 3 kg, no added mass) meet head-on with ε = 0.6:
    momentum is kept, the separation speed is ε times the approach speed (Eq. 11), and the logged
    dissipation equals the kinetic energy before minus after, ½ μ (1 − ε²) Δv² with μ the reduced
    mass. With added mass c_m the floes' kinetic energy is ½ m (1 + c_m) V² (Eq. 5): the same
    collision then dissipates (1 + c_m) times as much, with the same velocities."""
    floes = _floes([0.3, -0.1], [0.02], mass=1.0)
    floes.loc[1, "mass"] = 3.0
    added = simulate_chains(_free(floe_count=2, restitution=0.6, c_m=0.5), floes=floes, keep_floes=True, dt=1e-3)
    result = simulate_chains(_free(floe_count=2, restitution=0.6, c_m=0.0), floes=floes, keep_floes=True, dt=1e-3)
    np.testing.assert_allclose(added.floes["velocity"], result.floes["velocity"], rtol=1e-14)
    np.testing.assert_allclose(added.summary["dissipated_energy"], 1.5 * result.summary["dissipated_energy"], rtol=1e-12)
    summary = result.summary.iloc[0]
    assert summary["collisions"] == 1 and summary["status"] == "ok"
    v = result.floes["velocity"].to_numpy()
    np.testing.assert_allclose(1.0 * v[0] + 3.0 * v[1], 1.0 * 0.3 + 3.0 * -0.1, atol=1e-14)
    np.testing.assert_allclose(v[1] - v[0], 0.6 * 0.4, atol=1e-14)
    before = 0.5 * (1.0 * 0.3**2 + 3.0 * 0.1**2)
    after = 0.5 * (1.0 * v[0] ** 2 + 3.0 * v[1] ** 2)
    mu = 1.0 * 3.0 / 4.0
    np.testing.assert_allclose(before - after, 0.5 * mu * (1 - 0.6**2) * 0.4**2, rtol=1e-12)
    np.testing.assert_allclose(summary["dissipated_energy"], before - after, rtol=1e-12)


def test_soft_contact_spring_dashpot():
    """Spring–dashpot contact: an unforced head-on pair bounces, losing energy to the dashpot only."""
    floes = _floes([0.1, -0.1], [0.01], mass=1.0)
    result = simulate_chains(_free(floe_count=2, contact="soft", contact_stiffness=500.0, contact_damping=2.0),
                             floes=floes, keep_floes=True, dt=1e-3)
    v = result.floes["velocity"].to_numpy()
    assert v[0] < 0 < v[1]
    assert result.summary["status"].iloc[0] == "ok"
    lost = 0.5 * 1.1 * (0.1**2 * 2 - np.sum(v**2))  # inertia m (1 + c_m), c_m = 0.1
    assert lost > 0
    np.testing.assert_allclose(result.summary["dissipated_energy"].iloc[0], lost, rtol=0.01)


@pytest.mark.parametrize("column, value, message", [
    ("floe_count", 0, "'floe_count' out of range"),
    ("diameter", 0.0, "'diameter' out of range"),
    ("thickness", -0.1, "'thickness' out of range"),
    ("concentration", 1.5, "'concentration' out of range"),
    ("restitution", 2.0, "'restitution' out of range"),
    ("boundary", "wrapped", "'boundary' has 'wrapped'"),
    ("hs", 0.0, "no energy"),
])
def test_bad_chain_input_is_refused(column, value, message):
    """Bad chain input (non-positive sizes, concentrations above 1, unknown boundaries, seas with
    no energy, ...) is refused with the column and rows before any launch."""
    chains = pd.DataFrame({"sea": ["jonswap"], "hs": [1.0], "tp": [8.0], "depth": [100.0]})
    chains[column] = value
    with pytest.raises(ValueError, match=message):
        simulate_chains(chains, dt=0.01)


@pytest.mark.parametrize("options, fragment", [
    (dict(dt=0.0), "'dt'"), (dict(dt=0.2), "'dt'"), (dict(contact_rounds=0), "'contact_rounds'"),
    (dict(event_capacity=-1), "'event_capacity'"), (dict(floes_per_thread=0), "'floes_per_thread'"),
])
def test_bad_chain_options_are_refused(options, fragment):
    """Steps, pass rounds, capacities and run lengths outside their range raise ValueError naming the
    option, before anything runs."""
    with pytest.raises(ValueError, match=fragment):
        simulate_chains(_free(floe_count=3, duration=0.01), **options)


def test_overlapping_initial_floes_are_refused():
    """Floes placed overlapping are refused, naming the chain and the floes."""
    floes = _floes([0, 0, 0], [0.01, -0.05])
    with pytest.raises(ValueError, match="overlap initially"):
        simulate_chains(_free(floe_count=3), floes=floes)


def test_thread_groups_give_the_same_bits():
    """Groups of chains run in CPU threads give the same tables as one thread."""
    chains = pd.DataFrame({"floe_count": [12000, 9000, 3000], "frequency": 1.0, "amplitude": 0.02, "duration": 0.05,
                           "concentration": 0.97, "restitution": 0.7}, index=["a", "b", "c"])
    one = simulate_chains(chains, threads=1)
    two = simulate_chains(chains, threads=2)
    assert two.timings["threads"] == 2
    assert (one.summary["status"] == "ok").all()
    pd.testing.assert_frame_equal(one.summary, two.summary, check_exact=True)
