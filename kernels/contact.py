"""Rigid contact between neighbouring disks: pitch-corrected edges and collision impulse.

Eqs. 9–10 (closest edges with the disk pitched to the local wave slope) and Eqs. 11–12
(momentum conservation with a restitution law), written for unequal masses so that floe
chains can reuse them; with equal masses they reduce to the paper's Eq. 12.
"""

import warp as wp

from .waves import surface_slope, wave_envelope, wave_phase

from .precision import real

f64 = wp.float64


@wp.func
def half_chord(diameter: real, slope: real):
    """Horizontal half-extent (D/2) cos Θ = D / (2 sqrt(1 + tan² Θ)) [m] of a disk pitched to slope tan Θ (Eqs. 9–10)."""
    return real(0.5) * diameter / wp.sqrt(real(1.0) + slope * slope)


@wp.func
def pitched_half_chord(
    diameter: real,
    x: real,
    t: wp.float64,
    amplitude: real,
    t_s: wp.float64,
    beta: wp.float64,
    wavenumber: wp.float64,
    omega: wp.float64,
    phase: wp.float64,
):
    """Half chord [m] of a disk at centre x [m] and time t [s], pitched to the wave slope there (Eq. 10)."""
    envelope = wave_envelope(t, amplitude, t_s, beta)
    slope = surface_slope(envelope, wavenumber, real(wp.cos(wave_phase(x, t, wavenumber, omega, phase))))
    return half_chord(diameter, slope)


@wp.func
def collision_velocities(
    velocity_back: real,
    velocity_front: real,
    mass_back: real,
    mass_front: real,
    restitution: real,
):
    """Post-collision velocities [m/s] of a back (up-wave) and front (down-wave) body.

    Conserves momentum (Eq. 11a) and sets the separation speed to ε times the approach speed
    (Eq. 11b): v_b' = (m_b v_b + m_f v_f − m_f ε (v_b − v_f)) / (m_b + m_f) and
    v_f' = (m_b v_b + m_f v_f + m_b ε (v_b − v_f)) / (m_b + m_f); Eq. 12 for m_b = m_f.
    Returns (v_back_after, v_front_after).
    """
    total_mass = mass_back + mass_front
    momentum = mass_back * velocity_back + mass_front * velocity_front
    approach = velocity_back - velocity_front
    return (momentum - mass_front * restitution * approach) / total_mass, (
        momentum + mass_back * restitution * approach
    ) / total_mass
