"""Wave attenuation computed from the floes (coupled energy balance): the drag-only analytic
profile, energy closure with collisions, and the command that runs it."""

import numpy as np
import pandas as pd
import pytest

from floewarp.attenuation import attenuate, drag_only_profile, floe_layout, floe_size_distribution
from floewarp.cli import main


def held_chain(c_d):
    """The coupled solve of 40 floes held in place (0.4 m floes at 80 % under a 1 Hz wave of 20 mm
    on 0.83 m of water) with drag c_d, and the analytic drag-only amplitudes at its nodes."""
    chains = pd.DataFrame({"floe_count": [40], "boundary": "open", "held": 1, "frequency": 1.0, "amplitude": 0.02,
                           "c_d": c_d, "concentration": 0.8, "t_s": 0.0}, index=["held"])
    result = attenuate(chains, periods=10, average_periods=8, replicates=1, tolerance=0.005)
    exact, _ = drag_only_profile(result.profile["x"], 0.02, 1.0, 0.83, 0.4, 0.8, c_d)
    return result, exact


def test_held_floes_with_quadratic_drag_follow_the_analytic_profile():
    """Floes held in place (V = 0), no collisions, quadratic drag (c_d = 0.5) under a 1 Hz, 20 mm
    wave: the coupled solve gives a(x) = 1 / (α x + 1/a0), not an exponential (Herman et al. 2019),
    with α = c_d W ω³ coth³(kh) 4/(3π) / (g c_g D²/c) from the drag law (drag_only_profile), within
    2 % along the whole chain (the amplitude halves over it), and the energy closes within 2 %."""
    result, exact = held_chain(0.5)
    profile = result.profile
    assert profile["amplitude"].iloc[-1] < 0.55 * 0.02
    np.testing.assert_allclose(profile["amplitude"], exact, rtol=0.02)
    summary = result.summary.iloc[0]
    assert summary["converged"] and abs(summary["energy_closure"]) < 0.02
    assert summary["dissipation_collisions"] == 0 and summary["dissipation_drag"] > 0
    # Not an exponential: ln a(x) is convex, and a fitted exponential misses the ends by > 5 %.
    fitted = 0.02 * np.exp(-result.alpha["alpha"].iloc[0] * profile["x"])
    assert np.max(np.abs(fitted / profile["amplitude"] - 1)) > 0.05


def test_held_floes_under_strong_drag_converge_without_averaging():
    """Held floes under three times the drag (c_d = 1.5): the chain takes 97 % of the wave
    energy, and the solve still converges in a few deterministic iterations (no Polyak averaging:
    held floes do not scatter), to a(x) = 1 / (α x + 1/a0) within 2 % all along the chain, the
    transmitted amplitude included (convergence is judged against the flux left where that is
    less than the flux taken: judged against the flux taken only, the far end was 10 % off), with
    the books closed."""
    result, exact = held_chain(1.5)
    profile = result.profile
    assert profile["amplitude"].iloc[-1] < 0.2 * 0.02
    np.testing.assert_allclose(profile["amplitude"], exact, rtol=0.02)
    summary = result.summary.iloc[0]
    assert summary["converged"] and summary["iterations"] <= 6
    assert (result.history["averaged"] == 0).all()
    assert abs(summary["energy_closure"]) < 1e-3


def test_the_solve_averages_energies_and_settles_the_flux_left():
    """Two hand-worked rules of the fixed-point solve: the Polyak mean of marched profiles is the
    profile of their mean energy (so the mean profile's flux is the mean of their fluxes), and a
    flux profile's error is measured against the smaller of the flux the chain takes out and the
    flux left at each node, at least a thousandth of the incident flux."""
    from floewarp.attenuation import _ChainSolve, _mean_profile

    profiles = [np.array([[3.0, 1.0]]), np.array([[4.0, 0.0]])]
    np.testing.assert_allclose(_mean_profile(profiles), [[np.sqrt(12.5), np.sqrt(0.5)]], rtol=1e-15)
    flux = np.array([100.0, 60.0, 5.0, 0.01])                    # takes 99.99 W/m of 100
    np.testing.assert_allclose(_ChainSolve.scale(flux), [99.99, 60.0, 5.0, 0.1], rtol=1e-15)
    weak = np.array([100.0, 99.99, 99.9])                        # takes 0.1 W/m: the floor, 0.1
    np.testing.assert_allclose(_ChainSolve.scale(weak), [0.1, 0.1, 0.1], rtol=1e-12)


def test_energy_closes_in_a_colliding_chain():
    """Free floes colliding under a regular 0.8 Hz wave (lab scale, ε = 0.5, four replicate chains):
    the solve converges, the incident minus the transmitted energy flux equals what the floes
    dissipate in collisions, drag and moorings (and gain) within 0.5 % (the solved profile removes
    exactly what the floes took; what is left is the integrator's own energy residual), the
    attenuation is positive, resolved (more than two standard errors of the runs' scatter), and
    mostly from the collisions."""
    chains = pd.DataFrame({"frequency": 0.8, "amplitude": 0.02, "floe_count": 60, "boundary": "open", "concentration": 0.9,
                           "restitution": 0.5, "c_d": 0.01, "t_s": 0.0, "diameter_spread": 0.2}, index=["lab"])
    result = attenuate(chains, periods=40, average_periods=30, floes_per_bin=6, replicates=4)
    summary = result.summary.iloc[0]
    assert summary["converged"] and summary["status"] == "ok"
    assert abs(summary["energy_closure"]) < 0.005, summary["energy_closure"]
    assert 0.5 < summary["transmission"] < 0.99 and result.alpha["alpha"].iloc[0] > 0
    assert 0 < summary["alpha_peak_stderr"] < 0.5 * summary["alpha_peak"]
    assert summary["dissipation_collisions"] > summary["dissipation_drag"]


def test_floes_never_feed_the_sea_and_unfinished_solves_are_flagged():
    """Thick 30 m floes in a steep 6 s JONSWAP sea (half a wavelength long, beyond the point-slope
    model's range): the per-component split of the floes' power leaks between components and can
    go negative, yet the solve must not make wave energy (transmission ≤ 1, no component above its
    incident amplitude anywhere), and a solve stopped before converging says so in its status
    rather than passing for a result."""
    chains = pd.DataFrame({"sea": "jonswap", "hs": 6.0, "tp": 6.0, "components": 8, "depth": 500.0, "diameter": 30.0,
                           "thickness": 1.0, "floe_count": 12, "boundary": "open", "concentration": 1.0,
                           "restitution": 0.3, "c_d": 0.01, "t_s": 0.0, "diameter_spread": 0.3}, index=["steep"])
    result = attenuate(chains, dt=0.02, periods=6, average_periods=4, floes_per_bin=2, replicates=1, max_iterations=2)
    summary = result.summary.iloc[0]
    assert 0.0 <= summary["transmission"] <= 1.0
    incident = result.alpha.set_index("component")["amplitude_in"]
    assert (result.profile["amplitude"].to_numpy() <= incident[result.profile["component"]].to_numpy() * (1 + 1e-12)).all()
    assert not summary["converged"] and "unconverged" in summary["status"]
    # The cost is recorded: every run's floe-steps (12 floes, one replicate, 2 runs of 6 periods).
    steps_per_run = round(6 * 6.0 / 0.02)
    assert result.timings["floe_steps"] == 2 * 12 * steps_per_run
    assert 0 < result.timings["chain_seconds"] <= result.timings["seconds"]


def test_the_power_taken_is_the_net_power_shared_by_positive_components():
    """Per bin: the floes take the bin's net power when it is positive, split over the components
    in proportion to their positive powers, and nothing when the net is negative (floes do not
    feed the sea); a component with negative power gets nothing. Hand-worked values."""
    from floewarp.attenuation import power_taken

    powers = np.array([[3.0, 1.0, -1.0, 0.0],
                       [1.0, -2.0, -1.0, 0.0],
                       [-2.0, 3.0, 0.5, 0.0]])  # 3 components x 4 bins
    taken = power_taken(powers)
    # bin 0: net 2, positive 3 and 1 -> 1.5 and 0.5; bin 1: net 2, positive 1 and 3 -> 0.5, 1.5;
    # bin 2: net -1.5 -> nothing; bin 3: nothing measured.
    expected = np.array([[1.5, 0.5, 0.0, 0.0],
                         [0.5, 0.0, 0.0, 0.0],
                         [0.0, 1.5, 0.0, 0.0]])
    np.testing.assert_allclose(taken, expected, rtol=1e-15, atol=0)
    assert (taken >= 0).all()


def test_a_bin_removes_what_its_floes_took_even_from_a_spent_component():
    """A bin whose split charges a nearly spent component more than it carries still removes the
    floes' net power: the shortfall comes from the components that carry energy, in proportion,
    and none gives more than it has; where the exponential already removes at least the target,
    the step is the exponential's. Hand-worked values (energies [J/m²], c_g [m/s], width 2 m)."""
    from floewarp.attenuation import _bin_step

    group = np.array([2.0, 1.0, 0.5])
    energy = np.array([10.0, 4.0, 0.01])                  # fluxes 20, 4, 0.005 W/m
    rate = np.array([0.0, 0.0, 50.0])                     # the split charges only the spent component
    after = _bin_step(energy, rate, target=6.0, width=2.0, group=group)
    removed = group * (energy - after)
    assert removed.sum() == pytest.approx(6.0, rel=1e-12)
    assert removed[2] == pytest.approx(0.005, rel=1e-9)   # all it had, no more
    assert removed[0] / removed[1] == pytest.approx(20.0 / 4.0, rel=1e-12)
    assert (after >= 0).all()
    strong = np.array([0.5, 0.5, 0.0])
    exponential = energy * np.exp(-strong * 2.0 / group)
    np.testing.assert_allclose(_bin_step(energy, strong, 1.0, 2.0, group), exponential, rtol=1e-15)
    # More than the bin carries: everything goes, nothing below zero.
    np.testing.assert_allclose(_bin_step(energy, rate, 1e3, 2.0, group), 0.0, atol=1e-15)


def test_a_bin_gives_back_the_work_its_floes_did_on_the_sea():
    """A bin whose floes did net work on the sea (negative net power, pushed by their
    neighbours) returns it to the components in proportion to the flux they bring (clipping it to
    zero rectified the runs' scatter into a loss nobody dissipated). Hand-worked values."""
    from floewarp.attenuation import _bin_step

    group = np.array([2.0, 1.0])
    energy = np.array([3.0, 2.0])                          # fluxes 6 and 2 W/m
    after = _bin_step(energy, np.zeros(2), target=-0.8, width=1.0, group=group)
    np.testing.assert_allclose(group * (after - energy), [0.6, 0.2], rtol=1e-14)


def test_the_exact_march_removes_exactly_the_floes_power_and_the_iterate_scales_it():
    """The solved profile's march (exact) removes exactly the bin's measured power, even where
    the exponential of its rates would take more; an iterate's march scales the power by the flux
    reaching the bin over the flux the run had there, to the power 1 + p (S ∝ E^(1+p)), and the
    rates by the same ratio to the power p. Hand-worked values."""
    from floewarp.attenuation import _bin_step

    group = np.array([1.0, 2.0])
    energy = np.array([4.0, 1.0])                          # fluxes 4 and 2 W/m
    rate = np.array([1.0, 2.0])                            # exponentials take 4(1-e^-1) + 2(1-e^-1) = 3.79 W/m
    exact = _bin_step(energy, rate, target=1.5, width=1.0, group=group, exact=True)
    removed = group * (energy - exact)
    assert removed.sum() == pytest.approx(1.5, rel=1e-13)
    share = np.array([4.0, 2.0]) * -np.expm1(-np.array([1.0, 1.0]))
    np.testing.assert_allclose(removed, 1.5 * share / share.sum(), rtol=1e-13)
    # The run forced the bin with twice the flux that reaches it: goal 3 W/m x (1/2)^1.5, and no
    # rates (so the whole goal is the shortfall, taken in proportion to the fluxes).
    iterate = _bin_step(energy, np.zeros(2), target=3.0, width=1.0, group=group, used_in=2 * energy, response=0.5)
    removed = group * (energy - iterate)
    assert removed.sum() == pytest.approx(3.0 * 0.5**1.5, rel=1e-13)
    np.testing.assert_allclose(removed / removed.sum(), [4 / 6, 2 / 6], rtol=1e-13)
    # Rates scale by (1/2)^0.5 (no power to reach, so no shortfall top-up hides them).
    strong = _bin_step(energy, rate, target=0.0, width=1.0, group=group, used_in=2 * energy, response=0.5)
    np.testing.assert_allclose(strong, energy * np.exp(-rate * 0.5**0.5 / group), rtol=1e-13)


def test_log_mean_is_the_mean_of_an_exponential():
    """The bin mean of a quantity varying exponentially between its ends: (a − b)/ln(a/b), the
    ends where they are equal, 0 where either is 0; checked against a quadrature."""
    from floewarp.attenuation import log_mean

    midpoints = (np.arange(200000) + 0.5) / 200000
    quadrature = np.mean(5.0 * np.exp(-2.0 * midpoints))
    assert log_mean(5.0, 5.0 * np.exp(-2.0)) == pytest.approx(quadrature, rel=1e-9)
    np.testing.assert_array_equal(log_mean(np.array([3.0, 0.0, 2.0]), np.array([3.0, 1.0, 0.0])), [3.0, 0.0, 0.0])


def test_floe_size_distributions():
    """The uniform FSD stays within D (1 ± spread); the power law N(>D) ∝ D^−2 between D/3 and 3D
    has the median its CDF gives; floe_layout lays replicate chains LABEL#r at the concentration."""
    rng = np.random.default_rng(0)
    uniform = floe_size_distribution("uniform", 10000, 2.0, rng, spread=0.3)
    assert uniform.min() >= 1.4 and uniform.max() <= 2.6
    power = floe_size_distribution("power", 200000, 3.0, rng, exponent=2.0)
    low, high = 1.0, 9.0
    median = low / np.sqrt(1 - 0.5 * (1 - (low / high) ** 2))
    assert power.min() >= low and power.max() <= high
    np.testing.assert_allclose(np.median(power), median, rtol=0.01)
    chains = pd.DataFrame({"floe_count": [50], "diameter": 3.0, "concentration": 0.7, "boundary": "open"}, index=["c"])
    floes = floe_layout(chains, 2, "power")
    assert set(floes["chain"]) == {"c#0", "c#1"}
    one = floes[floes["chain"] == "c#0"]
    span = one["position"].iloc[-1] - one["position"].iloc[0] + 0.5 * (one["diameter"].iloc[0] + one["diameter"].iloc[-1])
    covered = one["diameter"].sum()
    np.testing.assert_allclose(covered / (span + one["diameter"].mean() * (1 / 0.7 - 1)), 0.7, rtol=1e-9)
    with pytest.raises(ValueError, match="'fsd'"):
        floe_size_distribution("lognormal", 3, 1.0, rng)


def test_attenuate_command_on_a_jonswap_sea(tmp_path, capsys):
    """`floewarp attenuate` for a sea state, a floe-size distribution and a concentration prints
    α(f) and the energy split, writes the tables (units in the Parquet schema) and the a(x) /
    α(f) figure; the waves shorter than half the peak wavelength are damped ten times faster than
    those near the peak."""
    out = tmp_path / "att"
    code = main(["attenuate", "--hs", "2", "--tp", "8", "--floe-count", "45", "--replicates", "2", "--periods", "12",
                 "--average-periods", "8", "--floes-per-bin", "15", "--fsd", "power", "--max-iterations", "4",
                 "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0
    assert "incident flux" in printed and "energy closure" in printed and "alpha" in printed
    alpha = pd.read_parquet(out / "alpha.parquet")
    summary = pd.read_parquet(out / "attenuation.parquet")
    assert len(alpha) == 24 and summary["incident_flux"].iloc[0] > summary["transmitted_flux"].iloc[0]
    # The short waves beyond twice the peak frequency are damped far more than those near the peak.
    near_peak = alpha[(alpha["frequency"] > 0.1) & (alpha["frequency"] < 0.15)]["alpha"].mean()
    short = alpha[alpha["frequency"] > 0.25]["alpha"].mean()
    assert short > 10 * abs(near_peak), (short, near_peak)
    assert (out / "attenuation_hs2_tp8.png").stat().st_size > 10_000
