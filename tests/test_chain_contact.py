"""Dense packs of floes: resting contact, force transmission, the cooling of an inelastic gas
(Haff's law), contacts resolved at any concentration and sea, and the soft contact's convergence
to the hard one as its spring stiffens."""

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from floewarp.chains import CHAIN_COLUMNS, simulate_chains
from floewarp.sea import SEA_STREAM, jonswap_components

FLAT = dict(amplitude=0.0, c_d=0.0, t_s=0.0)


def _pushed(positions, push=0.02, duration=200.0):
    """A moored line of 0.4 m, 1.2 kg floes on a flat sea, every floe pushed down-wave by a steady
    drift force ``push`` [N] (Eq. 15, ramped up in about 0.5 s), averaged over the last quarter."""
    floes = pd.DataFrame({"chain": "line", "position": positions, "diameter": 0.4, "mass": 1.2, "velocity": 0.0})
    chains = pd.DataFrame([dict(FLAT, floe_count=len(positions), boundary="moored", M_d=push, restitution=0.5,
                                duration=duration, average_start=0.75 * duration)], index=["line"])
    return simulate_chains(chains, floes=floes, keep_floes=True, dt=0.01)


def test_a_pushed_floe_comes_to_rest_against_its_moored_neighbour():
    """A free floe pushed by a steady drift force M_d = 0.02 N against a moored neighbour (both ends
    of the line moored, the other end floe too far to reach): after a few bounces it rests in
    contact, its impacts end, it spends the rest of the run in contact, the pair's mean contact
    force equals the push (within 0.5 %), and the contact dissipates nothing once at rest."""
    result = _pushed([0.0, 0.7, 1.15])
    floes, summary = result.floes, result.summary.iloc[0]
    assert summary["status"] == "ok" and summary["unresolved_contacts"] == 0
    np.testing.assert_allclose(floes.loc[1, "contact_force_mean"], 0.02, rtol=0.005)
    assert floes.loc[0, "contact_force_mean"] == 0
    assert floes.loc[1, "contact_time_fraction"] > 0.9
    assert 1 <= floes.loc[1, "impacts"] <= 3 and summary["contact_events"] < 20
    assert abs(floes.loc[1, "velocity"]) < 1e-5
    assert abs(floes.loc[1, "dissipation"]) < 1e-8  # W, over the last quarter of the run


def test_a_column_of_floes_transmits_the_push_floe_to_floe():
    """Six floes pressed into the moored last one by the same push on each: every free floe is in
    equilibrium between its push and its two contacts, so the contact force grows by M_d from pair
    to pair (0.02, 0.04, 0.06, 0.08 N), each within 0.5 %, and the floes rest in contact."""
    result = _pushed(np.arange(6) * 0.41)
    force = result.floes["contact_force_mean"].to_numpy()
    assert result.summary["status"].iloc[0] == "ok"
    np.testing.assert_allclose(force[1:5], [0.02, 0.04, 0.06, 0.08], rtol=0.005)
    np.testing.assert_allclose(np.diff(force[1:5]), 0.02, rtol=0.005)
    assert (result.floes["contact_time_fraction"].iloc[1:] > 0.9).all()


def test_an_inelastic_gas_cools_as_haffs_law_predicts():
    """A 1D gas of 2000 equal floes on a periodic line (exponential gaps, Gaussian velocities of zero
    mean, ε = 0.9, unforced) cools while it stays homogeneous as T(t) = T0 / (1 + t/τ)² (Haff 1983),
    T the mean square velocity: each collision of relative speed Δv removes ¼ m (1 − ε²) Δv², which
    for Gaussian velocities is m (1 − ε²) T on average, so dT/dt = −2 c (1 − ε²) T with c the collisions
    per floe per second; c ∝ √T then gives τ = 1 / (c0 (1 − ε²)). With c0 measured over the first
    2 s, T follows Haff's law within 10 % up to t = τ, and the collision rate falls as √T."""
    rng = np.random.default_rng(5)
    n, diameter = 2000, 0.4
    gaps = rng.exponential(diameter, n)
    position = np.concatenate([[0.0], np.cumsum(diameter + gaps[:-1])])
    length = position[-1] + diameter + gaps[-1]
    velocity = 0.1 * rng.standard_normal(n)
    velocity -= velocity.mean()
    state = pd.DataFrame({"chain": "gas", "position": position, "diameter": diameter, "mass": 1.0, "velocity": velocity})
    base = dict(FLAT, floe_count=n, boundary="periodic", restitution=0.9, concentration=n * diameter / length, c_m=0.0)

    def advance(state, duration):
        result = simulate_chains(pd.DataFrame([dict(base, duration=duration)], index=["gas"]), floes=state,
                                 keep_floes=True, dt=2e-3)
        assert result.summary["status"].iloc[0] == "ok"
        return result.floes[["chain", "position", "diameter", "mass", "velocity"]], result.summary.iloc[0]

    t0 = np.mean(velocity**2)
    _, first = advance(state, 2.0)
    c0 = first["collisions"] / (n * 2.0)
    tau = 1.0 / (c0 * (1 - 0.9**2))
    segment = round(tau / 4, 2)
    t = 0.0
    for _ in range(4):
        before = np.mean(state["velocity"] ** 2)
        state, summary = advance(state, segment)
        t += segment
        temperature = np.mean(state["velocity"] ** 2)
        np.testing.assert_allclose(temperature / t0, 1 / (1 + t / tau) ** 2, rtol=0.10)
        mid = np.sqrt(before * temperature) / t0
        np.testing.assert_allclose(summary["collision_rate_per_floe"] / c0, np.sqrt(mid), rtol=0.12)


def test_a_dense_chain_under_a_steep_sea_resolves_every_step():
    """Floes packed edge to edge (concentration 1) under a steep regular sea (a k = 0.25) and a field
    floe line of 0.95 concentration under JONSWAP, with inelastic contacts: every step ends with no
    pair overlapping while approaching (status 'ok', no unresolved contact), and the impacts stay
    physical: fewer than 10 per floe per wave period."""
    chains = pd.DataFrame({
        "floe_count": [200, 120], "boundary": "periodic", "concentration": [1.0, 0.95], "restitution": [0.3, 0.5],
        "frequency": 1.0, "amplitude": [0.0625, 0.0], "sea": ["regular", "jonswap"], "hs": 4.0, "tp": 8.0,
        "depth": [0.83, 200.0], "diameter": [0.4, 3.0], "thickness": [0.015, 0.5], "ice_density": [636.0, 917.0],
        "diameter_spread": [0.1, 0.3], "duration": 16.0}, index=["packed_lab", "packed_field"])
    lab = simulate_chains(chains.loc[["packed_lab"]], dt=1e-3).summary.iloc[0]
    field = simulate_chains(chains.loc[["packed_field"]], dt=0.01).summary.iloc[0]
    a, k, _, _ = jonswap_components(4.0, 8.0, 3.3, 32, 200.0, 9.81, np.random.default_rng([0, SEA_STREAM]))
    for summary, steepest in ((lab, 0.0625 * 5.0), (field, float(np.sum(a * k)))):
        assert summary["status"] == "ok" and summary["unresolved_contacts"] == 0
        assert summary["collisions"] > 100 and summary["impacts_per_floe_per_period"] < 10
        # Overlaps left at a step's end are those pitching alone makes (Eq. 9: the chords of two
        # floes of up to D (1 + spread) shrink by up to D/2 (1 − cos Θ) each), plus 1 mm.
        pitch = summary["diameter"] * (1 + summary["diameter_spread"]) * (1 - 1 / np.sqrt(1 + steepest**2))
        assert summary["max_overlap"] < 1e-3 + pitch, (summary["max_overlap"], pitch)


def _soft_restitution(stiffness, damping):
    """Restitution of the soft contact measured on the engine: two 1.2 kg floes meeting head-on."""
    floes = pd.DataFrame({"chain": "pair", "position": [0.0, 0.41], "diameter": 0.4, "mass": 1.2, "velocity": [0.05, -0.05]})
    chains = pd.DataFrame([dict(FLAT, floe_count=2, boundary="open", contact="soft", contact_stiffness=stiffness,
                                contact_damping=damping, duration=1.0)], index=["pair"])
    velocity = simulate_chains(chains, floes=floes, keep_floes=True, dt=1e-3).floes["velocity"].to_numpy()
    return (velocity[1] - velocity[0]) / 0.1


def test_soft_contact_converges_to_hard_contact_as_the_spring_stiffens():
    """Forced periodic lab chains (8 seeds) with soft contacts whose dashpot is set, for each spring
    stiffness k, to give the same restitution ε = 0.6 as the hard contacts (measured on a head-on
    pair): as k grows from 1e3 to 1e5 N/m the chain statistics approach the hard-contact ones.
    Each statistic (the impact rate and the dissipation rate) is compared through the relative
    difference of its ensemble means, in units of that difference's standard error over the seeds
    (about 1.7 % for the dissipation rate: the chains are chaotic, so soft and hard runs of one seed
    decorrelate and each seed is an independent draw). At 1e3 N/m the dissipation differs by more
    than 3 standard errors (measured: 10 %, 7.3 of them); from 1e4 N/m on, both statistics are within
    3 (measured: at most 2.0 %, 1.3 of them; a trial change of rounding alone moved those to 3.4 %,
    2.0 of them, and reordered the stiffer springs). The time floes spend in contact (zero for hard
    contact, of order the spring's period for a soft one) falls with every tenfold k."""
    chains = pd.DataFrame({"floe_count": 24, "boundary": "periodic", "frequency": 1.0, "amplitude": 0.03,
                           "concentration": 0.9, "restitution": 0.6, "diameter_spread": 0.2, "seed": np.arange(8),
                           "duration": 20.0}, index=[f"c{i}" for i in range(8)])
    columns = ["impact_rate_per_floe", "dissipation_rate"]
    stiffnesses = (1e3, 1e4, 1e5, 1e6)
    # Every variant in one run (chains are independent: each gets the bits it would get alone).
    variants = [chains.assign(contact="hard", contact_stiffness=CHAIN_COLUMNS["contact_stiffness"].default,
                              contact_damping=CHAIN_COLUMNS["contact_damping"].default)]
    for stiffness in stiffnesses:
        critical = 2 * np.sqrt(stiffness * 1.32 / 2)
        damping = brentq(lambda c: _soft_restitution(stiffness, c) - 0.6, 1e-3 * critical, 0.999 * critical, xtol=1e-3)
        variants.append(chains.assign(contact="soft", contact_stiffness=stiffness, contact_damping=damping)
                        .rename(index=lambda label: f"{label}/k{stiffness:g}"))
    summary = simulate_chains(pd.concat(variants)).summary
    hard = summary.iloc[:len(chains)]
    assert (hard["status"] == "ok").all()
    standard_errors, contact_time = [], []
    for k, stiffness in enumerate(stiffnesses, 1):
        soft = summary.iloc[k * len(chains):(k + 1) * len(chains)]
        assert (soft["status"] == "ok").all()
        difference = soft[columns].mean() / hard[columns].mean() - 1
        error = np.sqrt((soft[columns].var() + hard[columns].var()) / len(chains)) / hard[columns].mean()
        standard_errors.append(float(np.max(np.abs(difference) / error)))
        contact_time.append(float(soft["contact_time_fraction"].mean() - hard["contact_time_fraction"].mean()))
    assert standard_errors[0] > 3, standard_errors
    assert max(standard_errors[1:]) < 3, standard_errors
    assert contact_time[0] > contact_time[1] > contact_time[2] > contact_time[3], contact_time


def test_soft_contact_of_any_stiffness_is_stable():
    """The soft contact sub-steps on its own time scale, so a spring far too stiff for the step
    (k = 1e7 N/m: contact period 1.6 ms against dt = 10 ms) stays stable and, undamped, returns
    the energy it stored: the pair separates at its approach speed (within 1 %)."""
    floes = pd.DataFrame({"chain": "pair", "position": [0.0, 0.45], "diameter": 0.4, "mass": 1.2, "velocity": [0.1, -0.1]})
    chains = pd.DataFrame([dict(FLAT, floe_count=2, boundary="open", contact="soft", contact_stiffness=1e7,
                                contact_damping=0.0, duration=2.0, frequency=0.5)], index=["pair"])
    result = simulate_chains(chains, floes=floes, keep_floes=True, dt=0.01)
    velocity = result.floes["velocity"].to_numpy()
    assert result.summary["status"].iloc[0] == "ok"
    np.testing.assert_allclose(velocity, [-0.1, 0.1], rtol=0.01)
