"""A floe's free flight over one step (``kernels.chain``, phase 1): fixed-step RK4 of Eq. 5 (+ Eq. 15's
drift) or of the potential forcing, under a regular sea (one component, its later stages by
rotation), a spectral sea (many components, by moments about the floe) or the potential forcing's
per-component excitation. Each returns the step's end state, the floe's half extent and the sea's
slope and water velocity at the step's start (for the energy books)."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_sea import (MOMENT_SHIFT_LIMIT, acceleration_in_sea, add_angle, component_amplitude, pair_sea_at,
                        pair_stage, potential_acceleration, potential_sea_at, potential_stage, regular_acceleration, rotate,
                        sea_at, sea_moments, sea_scale, shifted_acceleration, shifted_slope, sincos_small)
from .chain_state import ChainSea, FORCING_SLOPE, FloeForcing, Floes, NeighbourBrackets
from .contact import half_chord
from .waves import sin_cos

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


def _potential_flight(sums_at, stage_at):
    """``free_flight_potential`` built on a build of the potential sums (``chain_sea._potential_sums``)."""

    @wp.func
    def free_flight_potential(sea: ChainSea, forcing: FloeForcing, floes: Floes, chain: int, f: int, t: wp.float64,
                              x: wp.float64, v: wp.float64, dt: wp.float64, brackets: NeighbourBrackets):
        """``free_flight_regular`` under the potential forcing (the same five values, any number of
        components): four direct sums over the components, one per RK4 stage, not the slope
        forcing's in-step rotations and moments. In the pair forcing's build each component's
        excitation is the floe's own among the neighbours in ``brackets``. The stage-1 "slope" it
        returns is the slope whose Eq. 5 force −m g ∂η/∂x equals the potential wave force,
        excitation − B₁₁ (V − V̄), which the energy books then charge to the sea (the radiated power
        B₁₁ (V − V̄) V goes back to it)."""
        half = f64(0.5) * dt
        sixth = dt / f64(6.0)
        excitation, _slope, water = sums_at(sea, forcing, chain, x, t, brackets)
        a1 = potential_acceleration(forcing, t, x, v, excitation, water)
        v2 = v + half * a1
        a2 = stage_at(sea, forcing, chain, t + half, x + half * v, v2, brackets)
        v3 = v + half * a2
        a3 = stage_at(sea, forcing, chain, t + half, x + half * v2, v3, brackets)
        v4 = v + dt * a3
        a4 = stage_at(sea, forcing, chain, t + dt, x + dt * v3, v4, brackets)
        x_new = x + sixth * (v + f64(2.0) * (v2 + v3) + v4)
        v_new = v + sixth * (a1 + f64(2.0) * (a2 + a3) + a4)
        end_slope, _end_water = sea_at(sea, forcing, chain, x_new, t + dt)  # the pitched edges need no excitation
        equivalent_slope = -(excitation - forcing.radiation_damping * (v - forcing.mean_velocity)) / (
            forcing.mass * forcing.gravity)
        return x_new, v_new, half_chord(floes.diameter[f], end_slope), equivalent_slope, water

    return free_flight_potential


#: The potential forcing's free flight in any sea, and the pair forcing's in a sea of many components
#: (each component's interaction at its kD: ``chain_sea._potential_sums``).
free_flight_potential = _potential_flight(potential_sea_at, potential_stage)
free_flight_pair = _potential_flight(pair_sea_at, pair_stage)


@wp.func
def free_flight_regular(sea: ChainSea, forcing: FloeForcing, floes: Floes, chain: int, f: int, t: wp.float64,
                        x: wp.float64, v: wp.float64, dt: wp.float64):
    """(position [m], velocity [m/s], pitched half extent [m]) of floe f of ``chain``, under a
    one-component sea, after one RK4 step of its free motion (Eq. 5 + Eq. 15 drift) from x [m],
    v [m/s] at t [s]; and the surface slope [-] and water velocity [m/s] at (x, t), stage 1."""
    half = f64(0.5) * dt
    sixth = dt / f64(6.0)
    # One component: one sin/cos per step. Stage 2 sits at phase θ + δ, δ = ½dt (kv − ω); stages
    # 3 and 4 and the end of the step differ from θ + δ and θ + 2δ by angles of order k a dt²,
    # so the accelerations wait only on a short rotation, not on a trigonometric call.
    m = sea.component_offset[chain]
    k = sea.wavenumber[m]
    w = sea.omega[m]
    amplitude = component_amplitude(sea, chain, m, x)
    coth_kh = sea.coth_kh[m]
    s0, c0 = sin_cos(k * x - w * t + sea.phase[m])
    delta = half * (k * v - w)
    sin_delta, cos_delta = sincos_small(delta)
    s2, c2 = add_angle(s0, c0, sin_delta, cos_delta)
    s22, c22 = add_angle(s2, c2, sin_delta, cos_delta)
    scaled = sea_scale(forcing, x, t) * amplitude
    slope = scaled * k * c0
    water = w * scaled * s0 * coth_kh
    a1 = f64(0.0)
    if forcing.forcing_model != FORCING_SLOPE:
        excitation = scaled * (forcing.excitation_sin * s0 + forcing.excitation_cos * c0)
        a1 = potential_acceleration(forcing, t, x, v, excitation, water)
        # The energy books charge −m g × slope to the sea: the slope of the potential wave force.
        slope = -(excitation - forcing.radiation_damping * (v - forcing.mean_velocity)) / (forcing.mass * forcing.gravity)
    else:
        a1 = acceleration_in_sea(forcing, t, x, v, slope, water)
    a2 = regular_acceleration(forcing, amplitude, k, w, coth_kh, t + half, x + half * v, v + half * a1, s2, c2)
    v2 = v + half * a1
    s3, c3 = rotate(s2, c2, k * half * half * a1)
    a3 = regular_acceleration(forcing, amplitude, k, w, coth_kh, t + half, x + half * v2, v + half * a2, s3, c3)
    v3 = v + half * a2
    s4, c4 = rotate(s22, c22, k * dt * half * a2)
    a4 = regular_acceleration(forcing, amplitude, k, w, coth_kh, t + dt, x + dt * v3, v + dt * a3, s4, c4)
    v4 = v + dt * a3
    displacement = sixth * (v + f64(2.0) * (v2 + v3) + v4)
    x_new = x + displacement
    v_new = v + sixth * (a1 + f64(2.0) * (a2 + a3) + a4)
    s5, c5 = rotate(s22, c22, k * (displacement - dt * v))
    end_amplitude = sea_scale(forcing, x_new, t + dt) * amplitude
    return x_new, v_new, half_chord(floes.diameter[f], end_amplitude * k * c5), slope, water


@wp.func
def free_flight_spectral(sea: ChainSea, forcing: FloeForcing, floes: Floes, chain: int, f: int, t: wp.float64,
                         x: wp.float64, v: wp.float64, dt: wp.float64):
    """``free_flight_regular`` under a sea of many components (the same five values)."""
    half = f64(0.5) * dt
    sixth = dt / f64(6.0)
    # Many components: one pass over them gives the stage-1 and stage-2 sums exactly and, for
    # stages 3, 4 and the end of the step, moments about the phases θ + δ_m and θ + 2δ_m, from
    # which those sums follow by a series in the small in-step shift k_m E (SeaMoments).
    moments = sea_moments(sea, chain, x, v, t, half)
    scale = sea_scale(forcing, x, t)
    slope_start = scale * moments.slope_start
    water_start = scale * moments.water_start
    a1 = acceleration_in_sea(forcing, t, x, v, slope_start, water_start)
    k_max = moments.largest_wavenumber
    a2 = shifted_acceleration(sea, forcing, chain, k_max, moments.mid_slope, moments.mid_water, f64(0.0),
                              t + half, x + half * v, v + half * a1)
    v2 = v + half * a1
    a3 = shifted_acceleration(sea, forcing, chain, k_max, moments.mid_slope, moments.mid_water, half * half * a1,
                              t + half, x + half * v2, v + half * a2)
    v3 = v + half * a2
    a4 = shifted_acceleration(sea, forcing, chain, k_max, moments.end_slope, moments.end_water, dt * half * a2,
                              t + dt, x + dt * v3, v + dt * a3)
    v4 = v + dt * a3
    displacement = sixth * (v + f64(2.0) * (v2 + v3) + v4)
    x_new = x + displacement
    v_new = v + sixth * (a1 + f64(2.0) * (a2 + a3) + a4)
    shift = displacement - dt * v
    slope = f64(0.0)
    if k_max * wp.abs(shift) < MOMENT_SHIFT_LIMIT:
        slope = sea_scale(forcing, x_new, t + dt) * shifted_slope(moments.end_slope, shift)
    else:
        slope, _water_velocity = sea_at(sea, forcing, chain, x_new, t + dt)
    return x_new, v_new, half_chord(floes.diameter[f], slope), slope_start, water_start
