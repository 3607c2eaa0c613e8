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
