"""The pair forcing along a chain (``forcing="pair"`` in ``simulate_chains``, issue 28 §4): each floe
takes the lone floe's potential forcing changed by its up-wave and its down-wave neighbour, each
through the pair table at that pair's running-mean gap. Checked against a plain numpy RK4 of the
composition written from the docstrings, against the two-disk engine's pair at a held gap, and
for the inputs it refuses."""

import numpy as np
import pandas as pd
import pytest

import floewarp
from chain_reference import rk4_step
from floewarp.hydrodynamics import RADIATION_MEMORY_PERIODS, disk_hydrodynamics
from floewarp.pair_hydrodynamics import pair_hydrodynamics, shipped_pair_table
from floewarp.sea import sea_components


def _pair_chain(**columns):
    base = {"floe_count": 3, "boundary": "open", "frequency": 1.3, "amplitude": 0.006, "t_s": 2.0, "c_d": 0.05,
            "concentration": 0.8, "forcing": "pair", "duration": 8.0}
    return pd.DataFrame([{**base, **columns}], index=["pair"])


def _reference_chain(row, dt, sea, excitation, interaction, lone_drift, inertia, damping, memory, floes=3):
    """A plain numpy float64 RK4 of an open chain of ``floes`` free floes under the pair forcing,
    written from the docstrings of ``kernels.chain_pair`` (direct sums over the components at
    every stage). Floe i obeys (m + A₁₁) Ẍ_i = Σ_m a_m(t) Re-part of F̂_m r_{i,m} e^{iθ_m}
    − B₁₁ (V_i − V̄_i) + drag + Σ_m D_{i,m} a_m(t₀)², with r_{i,m} the front-disk ratio at the mean
    gap of (i − 1, i) times the back-disk ratio at the mean gap of (i, i + 1) and D_{i,m} the lone
    drift coefficient plus the two pairs' changes, each linear in log s/D between the gap nodes
    (np.interp), a_m(t₀) the enveloped amplitude at the step's start, V̄ following
    dV̄/dt = (V − V̄)/τ inside a step from its running mean, and each pair's mean gap following
    ds̄/dt = (s − s̄)/τ by the exponential weight of V̄, fed the gap at each step's start.

    sea: (amplitude, wavenumber, omega, phase), arrays over the components; excitation F̂_m [N/m];
    interaction: (back ratio, front ratio, back drift change, front drift change), each of shape
    (components, gap nodes); lone_drift per component. Returns the final positions, velocities and
    mean gaps, and each floe's ratios (per component) at the first step."""
    amplitude, wavenumber, omega, phase = (np.atleast_1d(np.asarray(value, dtype=float)) for value in sea)
    back_ratio, front_ratio, back_drift, front_drift = interaction
    diameter = row["diameter"]
    area = np.pi * diameter**2 / 4
    coth = 1 / np.tanh(wavenumber * row["depth"])
    weight = 1 - np.exp(-dt / memory)
    log_nodes = np.log(shipped_pair_table().gap)

    def at(values, gap):
        log_gap = np.log(max(gap / diameter, 1e-9))
        interpolate = lambda part: np.array([np.interp(log_gap, log_nodes, line) for line in part])  # noqa: E731
        return interpolate(values.real) + 1j * interpolate(values.imag) if np.iscomplexobj(values) else interpolate(values)

    gap_at_rest = diameter * (1 / row["concentration"] - 1)
    x = np.arange(floes) * (diameter + gap_at_rest)
    v = np.zeros(floes)
    mean_v = np.zeros(floes)
    mean_gap = np.full(floes - 1, gap_at_rest)
    first_ratios = []
    for step in range(int(round(row["duration"] / dt))):
        t = step * dt
        envelope = 1.0 if t >= row["t_s"] else (t / row["t_s"]) ** row["beta"]
        x_new, v_new = np.empty(floes), np.empty(floes)
        for i in range(floes):
            ratio, drift = np.ones(len(wavenumber), dtype=complex), np.array(lone_drift, dtype=float)
            if i > 0:
                ratio, drift = ratio * at(front_ratio, mean_gap[i - 1]), drift + at(front_drift, mean_gap[i - 1])
            if i < floes - 1:
                ratio, drift = ratio * at(back_ratio, mean_gap[i]), drift + at(back_drift, mean_gap[i])
            force_drift = np.sum(drift * (envelope * amplitude) ** 2)
            if step == 0:
                first_ratios.append(ratio)

            def acceleration(s, position, velocity, ratio=ratio, force_drift=force_drift, i=i, start=t):
                grown = 1.0 if s >= row["t_s"] else (s / row["t_s"]) ** row["beta"]
                theta = wavenumber * position - omega * s + phase
                wave = grown * amplitude
                force = np.sum(np.real(excitation * ratio * (-1j * wave) * np.exp(1j * theta)))
                relative = np.sum(wave * omega * coth * np.sin(theta)) - velocity
                running = mean_v[i] + (s - start) / memory * (velocity - mean_v[i])
                force += -damping * (velocity - running) + row["water_density"] * row["c_d"] * area * abs(relative) * relative
                return (force + force_drift) / inertia

            x_new[i], v_new[i] = rk4_step(acceleration, t, x[i], v[i], dt)
        mean_gap += weight * ((x[1:] - x[:-1] - diameter) - mean_gap)
        mean_v += weight * ((x_new - x) / dt - mean_v)
        x, v = x_new, v_new
    return x, v, mean_gap, first_ratios


def test_a_pair_chain_follows_a_numpy_rk4_of_each_floe_among_its_neighbours():
    """Three free floes at λ/D 2.3, gaps s/D 0.25 at rest, in a wave too weak for contact, against
    the numpy RK4 of ``_reference_chain`` with one component: F̂ the lone floe's folded excitation,
    each floe's ratio the pair table's front-disk ratio at its up-wave pair's mean gap times its
    back-disk ratio at its down-wave pair's, its drift the lone floe's plus the two pairs' changes.
    The kernel's positions within 1e-11 m and velocities within 1e-10 m/s after 8 s; the three
    floes' excitations differ (the middle floe is sheltered on one side, reflected on the other)
    and the energy books close within 0.2 %."""
    chain = _pair_chain()
    dt = 1e-3
    result = floewarp.simulate_chains(chain, dt=dt, keep_floes=True)
    summary = result.summary.iloc[0]
    assert summary["status"] == "ok" and summary["collisions"] == 0
    assert summary["domain"] == ""  # the lab's floes (d/D 0.024) on the lab's water: the table's own
    assert abs(summary["energy_residual"]) < 2e-3
    row = floewarp.validate_chains(chain).iloc[0]
    diameter, depth = row["diameter"], row["depth"]
    area = np.pi * diameter**2 / 4
    mass = row["ice_density"] * area * row["thickness"]
    _amplitude, wavenumber, omega, phase = (float(np.ravel(value)[0]) for value in sea_components(row))
    lone = disk_hydrodynamics(wavenumber, omega, depth, diameter, mass, row["thickness"], row["water_density"],
                              row["gravity"])
    nodes = shipped_pair_table().gap
    pair = pair_hydrodynamics(np.full(nodes.size, wavenumber), np.full(nodes.size, omega), depth, diameter, mass,
                              row["thickness"], row["water_density"], row["gravity"], nodes)
    excitation = complex(np.ravel(lone["folded_surge_excitation"])[0])
    lone_drift = float(np.ravel(lone["drift_coefficient"])[0])
    back_ratio = pair["folded_surge_excitation"][:, 0] / excitation
    front_ratio = pair["folded_surge_excitation"][:, 1] / excitation
    back_drift = pair["drift_coefficient"][:, 0] - lone_drift
    front_drift = pair["drift_coefficient"][:, 1] - lone_drift
    inertia = mass + float(np.ravel(lone["surge_added_mass"])[0])
    damping = float(np.ravel(lone["surge_damping"])[0])
    memory = RADIATION_MEMORY_PERIODS * 2 * np.pi / omega
    x, v, mean_gap, seen_ratios = _reference_chain(
        row, dt, (row["amplitude"], wavenumber, omega, phase), excitation,
        (back_ratio[None], front_ratio[None], back_drift[None], front_drift[None]), [lone_drift], inertia, damping, memory)
    n = 3
    gap_at_rest = diameter * (1 / row["concentration"] - 1)
    floes = result.floes.sort_values("index")
    assert np.ptp(x) > 2 * diameter and np.abs(x - np.arange(n) * (diameter + gap_at_rest)).max() > 1e-3
    seen_ratios = [complex(r[0]) for r in seen_ratios]
    assert abs(seen_ratios[0] - seen_ratios[1]) > 0.05 and abs(seen_ratios[1] - seen_ratios[2]) > 0.05
    np.testing.assert_allclose(floes["position"], x, rtol=0, atol=1e-11)
    np.testing.assert_allclose(floes["velocity"], v, rtol=0, atol=1e-10)
    np.testing.assert_allclose(floes["mean_gap"].iloc[:-1], mean_gap, rtol=0, atol=1e-11)
    assert np.isnan(floes["mean_gap"].iloc[-1])


def test_a_pair_chain_in_a_jonswap_sea_follows_a_numpy_rk4_component_by_component():
    """Three free floes at s/D 0.25 in a weak JONSWAP sea of 32 components (T_p 0.9 s: the peak at
    kD 2.0), no contact, against the numpy RK4 of ``_reference_chain``: each component m takes the
    pair's interaction (ratios r_{i,m}, drifts D_{i,m}) at its own kD, A₁₁ and B₁₁ are the lone
    floe's at the peak, and the components outside the pair table's kD range (0.5–6) take its
    nearest kD node's interaction (those past the lone table have no excitation, and the lone drift
    of its nearest node). Positions within 1e-11 m and velocities within 1e-10 m/s after 6 s; the
    components' ratios differ from one another, the energy books close within 0.2 %, the summary
    counts the held components and its domain says table_edge."""
    chain = _pair_chain(sea="jonswap", hs=0.012, tp=0.9, duration=6.0)
    dt = 1e-3
    result = floewarp.simulate_chains(chain, dt=dt, keep_floes=True)
    summary = result.summary.iloc[0]
    assert summary["status"] == "ok" and summary["collisions"] == 0
    assert abs(summary["energy_residual"]) < 2e-3  # the books close with each component's excitation
    row = floewarp.validate_chains(chain).iloc[0]
    diameter, depth, gravity = row["diameter"], row["depth"], row["gravity"]
    area = np.pi * diameter**2 / 4
    mass = row["ice_density"] * area * row["thickness"]
    amplitude, wavenumber, omega, phase = sea_components(row)
    count = len(wavenumber)
    assert count == 32
    properties = (depth, diameter, mass, row["thickness"], row["water_density"], gravity)
    table = shipped_pair_table()
    nodes = table.gap
    kd = wavenumber * diameter
    peak = int(np.argmax(amplitude))
    outside = ((kd < table.kd[0]) | (kd > table.kd[-1])) & (np.arange(count) != peak)
    assert 0 < outside.sum() < count and summary["components_beyond_table"] == outside.sum()
    assert "table_edge" in summary["domain"].split("|")

    def at_kd(kd_values):
        k = kd_values / diameter
        return k, np.sqrt(gravity * k * np.tanh(k * depth))

    k_pair, w_pair = at_kd(np.clip(kd, table.kd[0], table.kd[-1]))
    k_pair, w_pair = np.where(outside, k_pair, wavenumber), np.where(outside, w_pair, omega)
    lone_range = floewarp.hydrodynamics.shipped_table().ranges()["kD"]
    past_lone = (kd < lone_range[0]) | (kd > lone_range[1])
    k_lone, w_lone = at_kd(np.clip(kd, *lone_range))
    k_lone, w_lone = np.where(past_lone, k_lone, wavenumber), np.where(past_lone, w_lone, omega)
    lone_drift = disk_hydrodynamics(k_lone, w_lone, *properties)["drift_coefficient"]
    lone_held = disk_hydrodynamics(k_pair, w_pair, *properties)
    solved = ~past_lone
    excitation = np.zeros(count, dtype=complex)
    excitation[solved] = disk_hydrodynamics(wavenumber[solved], omega[solved], *properties)["folded_surge_excitation"]
    pair = pair_hydrodynamics(np.repeat(k_pair, nodes.size), np.repeat(w_pair, nodes.size), *properties,
                              np.tile(nodes, count))
    folded = pair["folded_surge_excitation"].reshape(count, nodes.size, 2)
    back_ratio = folded[..., 0] / lone_held["folded_surge_excitation"][:, None]
    front_ratio = folded[..., 1] / lone_held["folded_surge_excitation"][:, None]
    drifts = pair["drift_coefficient"].reshape(count, nodes.size, 2) - lone_held["drift_coefficient"][:, None, None]
    at_peak = disk_hydrodynamics(wavenumber[peak:peak + 1], omega[peak:peak + 1], *properties)
    inertia = mass + float(at_peak["surge_added_mass"][0])
    damping = float(at_peak["surge_damping"][0])
    memory = RADIATION_MEMORY_PERIODS * 2 * np.pi / omega[peak]
    x, v, mean_gap, ratios = _reference_chain(row, dt, (amplitude, wavenumber, omega, phase), excitation,
                                              (back_ratio, front_ratio, drifts[..., 0], drifts[..., 1]), lone_drift,
                                              inertia, damping, memory)
    seen = ratios[1]
    n = 3
    gap_at_rest = diameter * (1 / row["concentration"] - 1)
    floes = result.floes.sort_values("index")
    assert np.ptp(seen[~outside].real) > 0.05  # the middle floe's ratio depends on each component's kD
    assert np.abs(x - np.arange(n) * (diameter + gap_at_rest)).max() > 1e-3
    np.testing.assert_allclose(floes["position"], x, rtol=0, atol=1e-11)
    np.testing.assert_allclose(floes["velocity"], v, rtol=0, atol=1e-10)
    np.testing.assert_allclose(floes["mean_gap"].iloc[:-1], mean_gap, rtol=0, atol=1e-11)


def test_a_held_two_floe_chain_feels_the_two_disk_pairs_drifts():
    """Two floes held at a gap (their mean gap stays the rest gap) feel, once the wave is up, the
    drift forces the two-disk engine's pair forcing reports for the same disks at the same gap
    (drift_force_1, drift_force_2 of ``simulate`` with pair_gap given): an end floe has one
    neighbour, so its drift is that pair's, within 1e-9 relative; under the other forcings the
    column is NaN."""
    chain = _pair_chain(floe_count=2, held=True, frequency=1.5, amplitude=0.02, concentration=0.4 / 0.45,
                        duration=4.0, c_d=0.0)
    floes = floewarp.simulate_chains(chain, keep_floes=True).floes.sort_values("index")
    row = floewarp.validate_chains(chain).iloc[0]
    gap = row["diameter"] * (1 / row["concentration"] - 1)
    case = pd.DataFrame({"frequency": [1.5], "amplitude": [0.02], "forcing": ["pair"], "pair_gap": [gap], "s0": [gap],
                         "duration": [2.0], "diameter": [row["diameter"]], "thickness": [row["thickness"]],
                         "ice_density": [row["ice_density"]], "K": [0.0], "C": [0.0]})
    disks = floewarp.simulate(case).summary.iloc[0]
    assert abs(disks["drift_force_2"] - disks["drift_force_1"]) > 1e-4  # the pair's split is not nothing
    np.testing.assert_allclose(floes["drift_force"], [disks["drift_force_1"], disks["drift_force_2"]], rtol=1e-9)
    slope = floewarp.simulate_chains(chain.assign(forcing="slope"), keep_floes=True).floes
    assert slope["drift_force"].isna().all() and slope["mean_gap"].isna().all()


@pytest.mark.parametrize("columns, message", [
    ({"M_d": 0.01}, r"column 'M_d' nonzero with forcing 'pair'.*drift_force"),
    ({"diameter_spread": 0.1}, r"forcing 'pair' with diameter_spread > 0"),
])
def test_pair_chains_refuse_what_the_forcing_does_not_model(columns, message):
    """A drift force given (it is the table's) and unlike floes (one floe's coefficients per chain)
    are refused before anything runs, naming the column and the row."""
    with pytest.raises(ValueError, match=message):
        floewarp.simulate_chains(_pair_chain(**columns))


def test_a_pair_chain_of_floes_the_pair_table_was_not_solved_for_says_so():
    """Floes past the pair table's thickest draft (d/D 0.095: thickness 60 mm at density 636
    kg/m³, against 0.06) carry its interaction over unchanged, which their summary's domain names
    (floewarp.validity.pair_interaction_carried), as a two-disk case's does."""
    summary = floewarp.simulate_chains(_pair_chain(thickness=0.06, duration=0.5)).summary.iloc[0]
    assert summary["status"] == "ok" and "pair_interaction_carried" in summary["domain"].split("|"), summary["domain"]


def test_per_component_books_of_a_pair_chain_in_a_jonswap_sea_are_refused():
    """The per-component power books (``resolve_components``, the coupled attenuation's) take each
    component's excitation from the sea's arrays; under the pair forcing in a JONSWAP sea each
    component's excitation is the floe's own among its neighbours at its kD, which those books do
    not see, so the call is refused before anything runs, naming the row."""
    with pytest.raises(ValueError, match=r"resolve_components with forcing 'pair' and sea 'jonswap' in row\(s\) 'pair'"):
        floewarp.simulate_chains(_pair_chain(sea="jonswap", hs=0.01, tp=0.9, duration=0.1), resolve_components=True)


def test_the_coupled_attenuation_refuses_the_pair_forcing():
    """The coupled attenuation balances each sea component's energy against what the floes take
    from it; the pair forcing's drift forces are not booked per component (as a given M_d is not),
    so ``attenuate`` refuses it before anything runs, naming the chain."""
    with pytest.raises(ValueError, match=r"chain\(s\) \['pair'\]: forcing 'pair'.*coupled solve"):
        floewarp.attenuate(_pair_chain(floe_count=12))
