"""Incident regular wave: transient envelope, surface slope and surface particle velocity.

Pointwise ``@wp.func`` physics of the paper's Eqs. 6 and 7b (Yiew et al. 2017, Sec. III A).
All quantities are float64 SI: metres, seconds, radians.
"""

import warp as wp

f64 = wp.float64


@wp.func
def wave_envelope(t: wp.float64, amplitude: wp.float64, t_s: wp.float64, beta: wp.float64):
    """Transient envelope â(t) [m] of Sec. III A.

    â = α t^β for 0 ≤ t ≤ t_s and â = a_m after, with α = a_m / t_s^β so the envelope is
    continuous at t_s. ``t_s <= 0`` means a wave at full amplitude from t = 0.
    """
    if t >= t_s or t_s <= f64(0.0):
        return amplitude
    if t <= f64(0.0):
        return f64(0.0)
    return amplitude * wp.pow(t / t_s, beta)


@wp.func
def wave_phase(x: wp.float64, t: wp.float64, wavenumber: wp.float64, omega: wp.float64, phase: wp.float64):
    """Phase kx − ωt + φ₀ [rad] of the surface elevation η = â sin(kx − ωt + φ₀) (Eq. 6)."""
    return wavenumber * x - omega * t + phase


@wp.func
def surface_slope(envelope: wp.float64, wavenumber: wp.float64, wave_phase_value: wp.float64):
    """Surface slope ∂η/∂x = â k cos(kx − ωt + φ₀) [-] (Eq. 6 differentiated)."""
    return envelope * wavenumber * wp.cos(wave_phase_value)


@wp.func
def surface_particle_velocity(
    envelope: wp.float64, omega: wp.float64, coth_kh: wp.float64, wave_phase_value: wp.float64
):
    """Horizontal velocity of the surface water particle V_w = ω â sin(kx − ωt + φ₀) coth(kh) [m/s] (Eq. 7b)."""
    return omega * envelope * wp.sin(wave_phase_value) * coth_kh


# π/2 split for the Cody–Waite reduction (fdlibm's pio2_1, pio2_1t): n × PIO2_HIGH is exact for
# |n| < 2^20, so the reduced argument keeps full precision for |θ| up to about 1.6e6 rad.
PIO2_HIGH = wp.constant(f64(1.57079632673412561417e00))
PIO2_LOW = wp.constant(f64(6.07710050650619224932e-11))
TWO_OVER_PI = wp.constant(f64(0.63661977236758134308))


@wp.func
def sin_cos(theta: wp.float64):
    """(sin θ, cos θ) of a wave phase θ [rad] with one reduction by π/2 and two Taylor polynomials on
    [−π/4, π/4] (truncation below 4e-17); absolute error about 1e-16 for |θ| < 1.6e6 rad.
    One call costs less than one libm sin, and the sea sums need both of them at every stage."""
    quadrant = wp.floor(theta * TWO_OVER_PI + f64(0.5))
    r = (theta - quadrant * PIO2_HIGH) - quadrant * PIO2_LOW
    r2 = r * r
    s = r + r * r2 * (f64(-1.0 / 6.0) + r2 * (f64(1.0 / 120.0) + r2 * (f64(-1.0 / 5040.0) + r2 * (
        f64(1.0 / 362880.0) + r2 * (f64(-1.0 / 39916800.0) + r2 * (f64(1.0 / 6227020800.0)
                                                                   + r2 * f64(-1.0 / 1307674368000.0)))))))
    c = f64(1.0) + r2 * (f64(-0.5) + r2 * (f64(1.0 / 24.0) + r2 * (f64(-1.0 / 720.0) + r2 * (
        f64(1.0 / 40320.0) + r2 * (f64(-1.0 / 3628800.0) + r2 * (f64(1.0 / 479001600.0) + r2 * (
            f64(-1.0 / 87178291200.0) + r2 * f64(1.0 / 20922789888000.0))))))))
    q = int(quadrant - f64(4.0) * wp.floor(quadrant * f64(0.25)))
    if q == 0:
        return s, c
    if q == 1:
        return c, -s
    if q == 2:
        return -s, -c
    return -c, s
