"""Analytic limits and conservation laws of the model."""

import numpy as np
import pandas as pd

import floewarp


def test_long_wave_surge_rao_tends_to_one_over_one_plus_cm():
    """Slope sliding without drag or mooring (c_d = K = C = 0): in long, gentle waves the surge RAO
    a_surge tanh(kh)/a_m (Eq. 1) tends to 1/(1 + c_m) (Sec. III A), here within 2 %."""
    cases = floewarp.grid(frequency=[0.2, 0.3], c_m=[0.0, 0.1, 0.5], amplitude=0.002, c_d=0.0, K=0.0, C=0.0,
                          s0=5.0, t_s=40.0, duration=200.0)
    summary = floewarp.simulate(cases, steady_window=120.0).summary
    assert (summary["n_collisions"] == 0).all()
    for j in (1, 2):
        np.testing.assert_allclose(summary[f"surge_rao_{j}"], 1 / (1 + summary["c_m"]), rtol=0.02)


def test_surge_phase_lag_is_wave_phase_at_rest_position():
    """Surge phases follow the incident wave: φ2 − φ1 = k (D + s0) (Sec. II E, Fig. 9b), in long waves."""
    cases = floewarp.grid(frequency=[0.3], amplitude=0.002, c_d=0.0, K=0.0, C=0.0, t_s=40.0, duration=200.0)
    summary = floewarp.simulate(cases, steady_window=120.0).summary.iloc[0]
    lag = np.mod(summary["surge_phase_2"] - summary["surge_phase_1"], 2 * np.pi)
    np.testing.assert_allclose(lag, summary["wavenumber"] * (summary["diameter"] + summary["s0"]), rtol=0.01)


def _unforced(restitution):
    return pd.DataFrame({
        "amplitude": [0.0], "c_d": [0.0], "K": [0.0], "C": [0.0], "restitution": [restitution],
        "initial_velocity_1": [0.12], "initial_velocity_2": [-0.05], "duration": [2.0],
    }, index=["unforced"])


def test_unforced_elastic_collision_conserves_momentum_and_energy():
    """Without forcing, an elastic collision (ε = 1, Eq. 12) keeps total momentum and kinetic
    energy to round-off, and the equal masses swap velocities."""
    result = floewarp.simulate(_unforced(1.0), trajectories=True)
    assert result.summary["n_collisions"].iloc[0] == 1
    before = result.trajectories.iloc[0]
    after = result.trajectories.iloc[-1]
    m = result.summary["mass"].iloc[0]
    np.testing.assert_allclose(m * (after.V1 + after.V2), m * (before.V1 + before.V2), atol=1e-13)
    np.testing.assert_allclose(after.V1**2 + after.V2**2, before.V1**2 + before.V2**2, rtol=1e-12)
    np.testing.assert_allclose([after.V1, after.V2], [before.V2, before.V1], atol=1e-13)
    event = result.events.iloc[0]
    np.testing.assert_allclose(event.t, 0.02 / 0.17, rtol=1e-9)  # gap s0 closed at 0.17 m/s


def test_zero_restitution_disks_leave_contact_together():
    """ε = 0 (perfectly inelastic): after the collision both disks move at the mean velocity and
    stay in contact, with one collision counted."""
    result = floewarp.simulate(_unforced(0.0), trajectories=True)
    summary = result.summary.iloc[0]
    assert summary["n_collisions"] == 1 and summary["resting_contacts"] == 0
    after = result.trajectories[result.trajectories["t"] > result.events["t"].iloc[0]]
    np.testing.assert_allclose(after.V1, 0.035, atol=1e-13)
    np.testing.assert_allclose(after.V2, 0.035, atol=1e-13)
    np.testing.assert_allclose(after.X2 - after.X1, summary["diameter"], atol=1e-9)


def test_chain_impulse_conserves_momentum_for_unequal_masses():
    """The shared impulse law (kernels/contact.py) conserves momentum for unequal masses and sets
    the separation speed to ε times the approach speed (Eq. 11)."""
    import warp as wp

    from floewarp.device import warp
    from floewarp.kernels.contact import collision_velocities

    warp()

    @wp.kernel
    def apply(v: wp.array(dtype=wp.float64), out: wp.array(dtype=wp.float64)):
        a, b = collision_velocities(v[0], v[1], v[2], v[3], v[4])
        out[0] = a
        out[1] = b

    v = wp.array(np.array([0.3, -0.1, 2.0, 0.5, 0.6]), dtype=wp.float64)
    out = wp.zeros(2, dtype=wp.float64)
    wp.launch(apply, dim=1, inputs=[v, out])
    a, b = out.numpy()
    np.testing.assert_allclose(2.0 * a + 0.5 * b, 2.0 * 0.3 + 0.5 * -0.1, atol=1e-15)
    np.testing.assert_allclose(b - a, 0.6 * 0.4, atol=1e-15)


def test_phase_sin_cos_matches_libm_to_a_few_ulp():
    """The chain kernels' one-reduction sin_cos and the small-angle rotation series agree with
    numpy's correctly rounded sin/cos: |error| ≤ 4e-16 for phases up to 1e6 rad (the Cody–Waite
    split keeps the reduced angle exact there), and ≤ 2e-16 for in-step angles below 0.4 rad,
    on both branches of the small-angle series."""
    import warp as wp

    from floewarp.kernels.chain_sea import sincos_small
    from floewarp.kernels.waves import sin_cos

    @wp.kernel
    def evaluate(theta: wp.array(dtype=wp.float64), out: wp.array2d(dtype=wp.float64)):
        i = wp.tid()
        s, c = sin_cos(theta[i])
        out[0, i] = s
        out[1, i] = c
        s, c = sincos_small(theta[i])
        out[2, i] = s
        out[3, i] = c

    rng = np.random.default_rng(3)
    phases = np.concatenate([np.linspace(-20, 20, 20001), rng.uniform(-1e6, 1e6, 20000), np.arange(-2000, 2000) * np.pi / 4])
    small = np.concatenate([np.linspace(-0.4, 0.4, 8001), rng.uniform(-5e-4, 5e-4, 2000)])
    theta = np.concatenate([phases, small])
    out = wp.zeros((4, theta.size), dtype=wp.float64, device="cpu")
    wp.launch(evaluate, dim=theta.size, inputs=[wp.array(theta, dtype=wp.float64, device="cpu"), out], device="cpu")
    values = out.numpy()
    n = phases.size
    assert np.abs(values[0, :n] - np.sin(phases)).max() <= 4e-16
    assert np.abs(values[1, :n] - np.cos(phases)).max() <= 4e-16
    assert np.abs(values[2, n:] - np.sin(small)).max() <= 2e-16
    assert np.abs(values[3, n:] - np.cos(small)).max() <= 2e-16
