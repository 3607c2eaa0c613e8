"""Incident regular wave: transient envelope, surface slope and surface particle velocity.

Pointwise ``@wp.func`` physics of the paper's Eqs. 6 and 7b (Yiew et al. 2017, Sec. III A).
SI units: metres, seconds, radians. Time, wavenumber, frequency and phase are float64; amplitudes,
slopes and velocities are the working precision ``real`` (``precision``: float64, or float32 in
``floewarp.kernels.float32``).
"""

import warp as wp

from .precision import real

f64 = wp.float64


@wp.func
def wave_envelope(t: wp.float64, amplitude: real, t_s: wp.float64, beta: wp.float64):
    """Transient envelope â(t) [m] of Sec. III A.

    â = α t^β for 0 ≤ t ≤ t_s and â = a_m after, with α = a_m / t_s^β so the envelope is
    continuous at t_s. ``t_s <= 0`` means a wave at full amplitude from t = 0.
    """
    if t >= t_s or t_s <= f64(0.0):
        return amplitude
    if t <= f64(0.0):
        return real(0.0)
    return amplitude * real(wp.pow(t / t_s, beta))


@wp.func
def wave_phase(x: real, t: wp.float64, wavenumber: wp.float64, omega: wp.float64, phase: wp.float64):
    """Phase kx − ωt + φ₀ [rad] of the surface elevation η = â sin(kx − ωt + φ₀) (Eq. 6), in
    float64 whatever the working precision (``precision``)."""
    return wavenumber * f64(x) - omega * t + phase


@wp.func
def surface_slope(envelope: real, wavenumber: wp.float64, cos_phase: real):
    """Surface slope ∂η/∂x = â k cos(kx − ωt + φ₀) [-] (Eq. 6 differentiated), from cos of the phase."""
    return envelope * real(wavenumber) * cos_phase


@wp.func
def surface_particle_velocity(envelope: real, omega: wp.float64, coth_kh: real, sin_phase: real):
    """Horizontal velocity of the surface water particle V_w = ω â sin(kx − ωt + φ₀) coth(kh) [m/s]
    (Eq. 7b), from sin of the phase."""
    return real(omega) * envelope * sin_phase * coth_kh


# Taylor coefficients of sin (S3 … S15) and cos (C2 … C16), evaluated here in Python: inside a
# kernel, real(1.0 / 6.0) would divide two float32 literals first.
S3 = wp.constant(real(-1 / 6.0))
S5 = wp.constant(real(1 / 120.0))
S7 = wp.constant(real(-1 / 5040.0))
S9 = wp.constant(real(1 / 362880.0))
S11 = wp.constant(real(-1 / 39916800.0))
S13 = wp.constant(real(1 / 6227020800.0))
S15 = wp.constant(real(-1 / 1307674368000.0))
C2 = wp.constant(real(-1 / 2.0))
C4 = wp.constant(real(1 / 24.0))
C6 = wp.constant(real(-1 / 720.0))
C8 = wp.constant(real(1 / 40320.0))
C10 = wp.constant(real(-1 / 3628800.0))
C12 = wp.constant(real(1 / 479001600.0))
C14 = wp.constant(real(-1 / 87178291200.0))
C16 = wp.constant(real(1 / 20922789888000.0))

# π/2 split for the Cody–Waite reduction (fdlibm's pio2_1, pio2_1t): n × PIO2_HIGH is exact for
# |n| < 2^20, so the reduced argument keeps full precision for |θ| up to about 1.6e6 rad.
PIO2_HIGH = wp.constant(f64(1.57079632673412561417e00))
PIO2_LOW = wp.constant(f64(6.07710050650619224932e-11))
TWO_OVER_PI = wp.constant(f64(0.63661977236758134308))


@wp.func
def sin_cos(theta: wp.float64):
    """(sin θ, cos θ) of a wave phase θ [rad] with one reduction by π/2 and two Taylor polynomials on
    [−π/4, π/4] (truncation below 4e-17); absolute error about 1e-16 for |θ| < 1.6e6 rad.
    One call costs less than one libm sin, and the sea sums need both of them at every stage.
    The reduction is float64 in either working precision (θ is the float64 phase of
    ``wave_phase``); the polynomials and the result are ``real`` (float32: error about 6e-8)."""
    quadrant = wp.floor(theta * TWO_OVER_PI + f64(0.5))
    r = real((theta - quadrant * PIO2_HIGH) - quadrant * PIO2_LOW)
    r2 = r * r
    s = r + r * r2 * (S3 + r2 * (S5 + r2 * (S7 + r2 * (S9 + r2 * (S11 + r2 * (S13 + r2 * S15))))))
    c = real(1.0) + r2 * (C2 + r2 * (C4 + r2 * (C6 + r2 * (C8 + r2 * (C10 + r2 * (C12 + r2 * (C14 + r2 * C16)))))))
    # Quadrant q = quadrant mod 4 picks (sin, cos) = (s, c), (c, −s), (−s, −c), (−c, s): written as
    # (s A + c B, c A − s B) with (A, B) = (cos qπ/2, sin qπ/2), without branches, because q is
    # random from floe to floe and a mispredicted branch costs more than the arithmetic.
    q = quadrant - f64(4.0) * wp.floor(quadrant * f64(0.25))
    odd = q - f64(2.0) * wp.floor(q * f64(0.5))
    cos_q = real((f64(1.0) - odd) * (f64(1.0) - q))
    sin_q = real(odd * (f64(2.0) - q))
    return s * cos_q + c * sin_q, c * cos_q - s * sin_q
