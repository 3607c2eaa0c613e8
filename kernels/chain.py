"""Long 1D chains of floes: one thread per floe per step, neighbours collide through per-pair kernels.

Each floe obeys Eq. 5 at its own position (slope sliding, drag, optional mooring) plus the
sigmoid drift force of Eq. 15, under a sea that is a sum of components (one for a regular
wave, many for a JONSWAP sea), optionally attenuated along x. A step is:

1. ``advance_floes``: fixed-step RK4 of every floe's free motion (no contact), keeping the
   state at the start of the step;
2. ``resolve_pairs``: hard contact by restitution (Eqs. 11–12 for unequal masses), one pair per
   thread, in passes over pairs of one parity at a time, so that no floe is touched by two
   threads at once (deterministic and race-free); the first contact of an untouched pair is
   moved back to its time of impact inside the step. Or a spring–dashpot contact (Shen &
   Ackley 1991), applied as an impulse over the step;
3. ``count_unresolved``: pairs still overlapping and approaching after the passes, reported.

All floes of all chains are flattened into one set of arrays (struct of arrays); a chain is a
contiguous run of floes. Units SI; positions of floe centres [m], velocities [m/s].
"""

import warp as wp

from .contact import collision_velocities, half_chord
from .sliding import sigmoid_ramp, sliding_force
from .waves import surface_particle_velocity, surface_slope, wave_envelope

f64 = wp.float64

wp.set_module_options({"enable_backward": False})

BOUNDARY_OPEN = wp.constant(0)
BOUNDARY_PERIODIC = wp.constant(1)
BOUNDARY_MOORED = wp.constant(2)
CONTACT_HARD = wp.constant(0)
CONTACT_SOFT = wp.constant(1)
HISTOGRAM_BINS = wp.constant(64)
# Contacts slower than this V_col [m/s] are resting: resolved, but not counted as collisions.
RESTING_SPEED = wp.constant(f64(1.0e-6))
# V_col histogram: log-spaced bins from 1e-4 to 1e2 m/s.
HISTOGRAM_LOG_LOW = wp.constant(f64(-4.0))
HISTOGRAM_LOG_SPAN = wp.constant(f64(6.0))


@wp.struct
class ChainSea:
    """Per-chain sea and physics (shape (chain_count,)) and sea components (shape (component_count,)).

    component_offset/component_count: the chain's run of components; amplitude a_m [m],
    wavenumber k_m [1/m], omega ω_m [rad/s], phase φ_m [rad], coth_kh coth(k_m h).
    t_s [s], beta: transient envelope on every component; attenuation [1/m]: amplitudes decay as
    exp(−attenuation (x − origin)); origin [m]; c_m; water_density [kg/m³]; gravity [m/s²];
    M_d [N] drift force per floe, kappa [1/s], t_m [s] (Eq. 15).
    """

    component_offset: wp.array(dtype=wp.int32)
    component_count: wp.array(dtype=wp.int32)
    amplitude: wp.array(dtype=wp.float64)
    wavenumber: wp.array(dtype=wp.float64)
    omega: wp.array(dtype=wp.float64)
    phase: wp.array(dtype=wp.float64)
    coth_kh: wp.array(dtype=wp.float64)
    t_s: wp.array(dtype=wp.float64)
    beta: wp.array(dtype=wp.float64)
    attenuation: wp.array(dtype=wp.float64)
    origin: wp.array(dtype=wp.float64)
    c_m: wp.array(dtype=wp.float64)
    water_density: wp.array(dtype=wp.float64)
    gravity: wp.array(dtype=wp.float64)
    M_d: wp.array(dtype=wp.float64)
    kappa: wp.array(dtype=wp.float64)
    t_m: wp.array(dtype=wp.float64)


@wp.struct
class ChainLayout:
    """Chains as runs of floes: floe_offset, floe_count, boundary (BOUNDARY_*), length [m] of a
    periodic domain, contact (CONTACT_*), restitution ε, stiffness [N/m] and damping [N s/m] of the
    soft contact; all shape (chain_count,). floe_chain: chain of each floe, shape (floe_count,)."""

    floe_offset: wp.array(dtype=wp.int32)
    floe_count: wp.array(dtype=wp.int32)
    boundary: wp.array(dtype=wp.int32)
    length: wp.array(dtype=wp.float64)
    contact: wp.array(dtype=wp.int32)
    restitution: wp.array(dtype=wp.float64)
    stiffness: wp.array(dtype=wp.float64)
    damping: wp.array(dtype=wp.float64)
    floe_chain: wp.array(dtype=wp.int32)


@wp.struct
class Floes:
    """Per-floe properties and state, shape (floe_count,): diameter D [m], mass [kg], c_d, mooring
    K [N/m] and C [N s/m], rest_position [m]; state position, velocity, their values at the start
    of the step, and the pitched half extents (Eqs. 9–10) now and at the start of the step [m];
    touched: 1 once a contact has changed the floe in this step."""

    diameter: wp.array(dtype=wp.float64)
    mass: wp.array(dtype=wp.float64)
    c_d: wp.array(dtype=wp.float64)
    K: wp.array(dtype=wp.float64)
    C: wp.array(dtype=wp.float64)
    rest_position: wp.array(dtype=wp.float64)
    position: wp.array(dtype=wp.float64)
    velocity: wp.array(dtype=wp.float64)
    position_start: wp.array(dtype=wp.float64)
    velocity_start: wp.array(dtype=wp.float64)
    half_extent: wp.array(dtype=wp.float64)
    half_extent_start: wp.array(dtype=wp.float64)
    touched: wp.array(dtype=wp.int32)


@wp.struct
class PairStatistics:
    """Accumulators of the pair (floe f, its down-wave neighbour), shape (floe_count,), each written
    only by the thread of that pair: collisions, v_col_sum [m/s], dissipated energy [J] and
    max_overlap [m]; per chain: v_col_histogram (chain_count, HISTOGRAM_BINS), unresolved pair-steps,
    event_count, and the event log (chain_count, capacity): time [s], pair, v_back, v_front [m/s]."""

    collisions: wp.array(dtype=wp.int32)
    v_col_sum: wp.array(dtype=wp.float64)
    dissipated: wp.array(dtype=wp.float64)
    max_overlap: wp.array(dtype=wp.float64)
    in_contact: wp.array(dtype=wp.int32)
    v_col_histogram: wp.array2d(dtype=wp.int32)
    unresolved: wp.array(dtype=wp.int32)
    event_count: wp.array(dtype=wp.int32)
    event_time: wp.array2d(dtype=wp.float64)
    event_pair: wp.array2d(dtype=wp.int32)
    event_v_back: wp.array2d(dtype=wp.float64)
    event_v_front: wp.array2d(dtype=wp.float64)


@wp.func
def sea_scale(sea: ChainSea, chain: int, x: wp.float64, t: wp.float64):
    """Factor [-] on every component's amplitude at x, t: transient envelope × attenuation."""
    scale = wave_envelope(t, f64(1.0), sea.t_s[chain], sea.beta[chain])
    if sea.attenuation[chain] > f64(0.0):
        scale = scale * wp.exp(-sea.attenuation[chain] * (x - sea.origin[chain]))
    return scale


@wp.func
def sea_at(sea: ChainSea, chain: int, x: wp.float64, t: wp.float64):
    """(surface slope ∂η/∂x [-], surface particle velocity V_w [m/s]) of the chain's sea at x, t:
    the sum over its components of Eqs. 6–7b, with envelope and attenuation."""
    scale = sea_scale(sea, chain, x, t)
    slope = f64(0.0)
    water_velocity = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * sea.amplitude[m]
        theta = sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m]
        slope += surface_slope(amplitude, sea.wavenumber[m], theta)
        water_velocity += surface_particle_velocity(amplitude, sea.omega[m], sea.coth_kh[m], theta)
    return slope, water_velocity


@wp.func
def floe_acceleration(sea: ChainSea, floes: Floes, chain: int, f: int, t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] of floe f: Eq. 5 at its own position plus the drift force M_d σ(t) of Eq. 15."""
    slope, water_velocity = sea_at(sea, chain, x, t)
    return acceleration_in_sea(sea, floes, chain, f, t, x, v, slope, water_velocity)


@wp.func
def acceleration_in_sea(sea: ChainSea, floes: Floes, chain: int, f: int, t: wp.float64, x: wp.float64, v: wp.float64,
                        slope: wp.float64, water_velocity: wp.float64):
    """Ẍ [m/s²] of floe f at x [m], v [m/s] from the sea's slope and surface velocity there."""
    diameter = floes.diameter[f]
    mass = floes.mass[f]
    force = sliding_force(mass, sea.gravity[chain], slope, sea.water_density[chain], floes.c_d[f],
                          f64(0.25) * f64(3.141592653589793) * diameter * diameter, water_velocity, v,
                          x - floes.rest_position[f], floes.K[f], floes.C[f])
    if sea.M_d[chain] != f64(0.0):
        force += sea.M_d[chain] * sigmoid_ramp(t, sea.kappa[chain], sea.t_m[chain])
    return force / (mass * (f64(1.0) + sea.c_m[chain]))


@wp.func
def sincos_small(delta: wp.float64):
    """(sin δ, cos δ) for |δ| ≲ 0.4 by Taylor series to δ¹⁴ (error below 1e-17 there)."""
    d2 = delta * delta
    s = delta * (f64(1.0) - d2 / f64(6.0) * (f64(1.0) - d2 / f64(20.0) * (f64(1.0) - d2 / f64(42.0) * (
        f64(1.0) - d2 / f64(72.0) * (f64(1.0) - d2 / f64(110.0) * (f64(1.0) - d2 / f64(156.0)))))))
    c = f64(1.0) - d2 / f64(2.0) * (f64(1.0) - d2 / f64(12.0) * (f64(1.0) - d2 / f64(30.0) * (
        f64(1.0) - d2 / f64(56.0) * (f64(1.0) - d2 / f64(90.0) * (f64(1.0) - d2 / f64(132.0) * (
            f64(1.0) - d2 / f64(182.0)))))))
    return s, c


@wp.func
def regular_acceleration(sea: ChainSea, floes: Floes, chain: int, f: int, m: int, t: wp.float64, x: wp.float64,
                         v: wp.float64, sin_phase: wp.float64, cos_phase: wp.float64):
    """Ẍ [m/s²] of floe f under the one-component sea m whose phase sin/cos at (x, t) are given:
    ``floe_acceleration`` without the trigonometric calls."""
    amplitude = sea_scale(sea, chain, x, t) * sea.amplitude[m]
    slope = amplitude * sea.wavenumber[m] * cos_phase
    water_velocity = sea.omega[m] * amplitude * sin_phase * sea.coth_kh[m]
    return acceleration_in_sea(sea, floes, chain, f, t, x, v, slope, water_velocity)


@wp.func
def rotate(sin_phase: wp.float64, cos_phase: wp.float64, delta: wp.float64):
    """(sin, cos) of the phase advanced by a small δ [rad] (angle addition)."""
    s, c = sincos_small(delta)
    return sin_phase * c + cos_phase * s, cos_phase * c - sin_phase * s


@wp.kernel
def advance_floes(sea: ChainSea, layout: ChainLayout, floes: Floes, clock: wp.array(dtype=wp.int32), dt: wp.float64):
    """One RK4 step of every floe's free motion; launch with dim = total floe count."""
    f = wp.tid()
    chain = layout.floe_chain[f]
    t = f64(clock[0]) * dt
    x = floes.position[f]
    v = floes.velocity[f]
    floes.position_start[f] = x
    floes.velocity_start[f] = v
    floes.half_extent_start[f] = floes.half_extent[f]
    floes.touched[f] = 0
    half = f64(0.5) * dt
    if sea.component_count[chain] == 1:
        # One component: one sin/cos per step; the stages rotate the phase by small angles.
        m = sea.component_offset[chain]
        k = sea.wavenumber[m]
        w = sea.omega[m]
        phase = k * x - w * t + sea.phase[m]
        s0 = wp.sin(phase)
        c0 = wp.cos(phase)
        a1 = regular_acceleration(sea, floes, chain, f, m, t, x, v, s0, c0)
        s2, c2 = rotate(s0, c0, half * (k * v - w))
        a2 = regular_acceleration(sea, floes, chain, f, m, t + half, x + half * v, v + half * a1, s2, c2)
        v2 = v + half * a1
        s3, c3 = rotate(s0, c0, half * (k * v2 - w))
        a3 = regular_acceleration(sea, floes, chain, f, m, t + half, x + half * v2, v + half * a2, s3, c3)
        v3 = v + half * a2
        s4, c4 = rotate(s0, c0, dt * (k * v3 - w))
        a4 = regular_acceleration(sea, floes, chain, f, m, t + dt, x + dt * v3, v + dt * a3, s4, c4)
        v4 = v + dt * a3
        x_new = x + (dt / f64(6.0)) * (v + f64(2.0) * (v2 + v3) + v4)
        floes.position[f] = x_new
        floes.velocity[f] = v + (dt / f64(6.0)) * (a1 + f64(2.0) * (a2 + a3) + a4)
        s5, c5 = rotate(s0, c0, k * (x_new - x) - w * dt)
        end_amplitude = sea_scale(sea, chain, x_new, t + dt) * sea.amplitude[m]
        floes.half_extent[f] = half_chord(floes.diameter[f], end_amplitude * k * c5)
        return
    a1 = floe_acceleration(sea, floes, chain, f, t, x, v)
    a2 = floe_acceleration(sea, floes, chain, f, t + half, x + half * v, v + half * a1)
    v2 = v + half * a1
    a3 = floe_acceleration(sea, floes, chain, f, t + half, x + half * v2, v + half * a2)
    v3 = v + half * a2
    a4 = floe_acceleration(sea, floes, chain, f, t + dt, x + dt * v3, v + dt * a3)
    v4 = v + dt * a3
    x_new = x + (dt / f64(6.0)) * (v + f64(2.0) * (v2 + v3) + v4)
    v_new = v + (dt / f64(6.0)) * (a1 + f64(2.0) * (a2 + a3) + a4)
    floes.position[f] = x_new
    floes.velocity[f] = v_new
    slope, _water_velocity = sea_at(sea, chain, x_new, t + dt)
    floes.half_extent[f] = half_chord(floes.diameter[f], slope)


@wp.func
def pair_of(layout: ChainLayout, f: int):
    """(front floe index, wrap offset [m], pass parity) of the pair whose back floe is f, or a front
    index of −1 where f has no down-wave neighbour. Passes: 0 for even pairs, 1 for odd pairs, 2 for
    the wrap-around pair of a periodic chain with an odd floe count (it shares a floe with pair 0)."""
    chain = layout.floe_chain[f]
    first = layout.floe_offset[chain]
    count = layout.floe_count[chain]
    i = f - first
    if i < count - 1:
        return f + 1, f64(0.0), i % 2
    if layout.boundary[chain] == BOUNDARY_PERIODIC and count >= 2:
        parity = 1
        if count % 2 == 1:
            parity = 2
        return first, layout.length[chain], parity
    return -1, f64(0.0), 0


@wp.func
def record_collision(stats: PairStatistics, chain: int, f: int, pair: int, t: wp.float64,
                     v_back: wp.float64, v_front: wp.float64, reduced_mass: wp.float64, restitution: wp.float64):
    """Count one collision of pair f: V_col = ½|v_back − v_front| (Eq. 13), the kinetic energy
    ½ μ (1 − ε²) (v_back − v_front)² it dissipates, its histogram bin and its event-log row."""
    v_col = f64(0.5) * wp.abs(v_back - v_front)
    stats.collisions[f] = stats.collisions[f] + 1
    stats.v_col_sum[f] = stats.v_col_sum[f] + v_col
    approach = v_back - v_front
    stats.dissipated[f] = stats.dissipated[f] + f64(0.5) * reduced_mass * (f64(1.0) - restitution * restitution) * approach * approach
    position = (wp.log10(wp.max(v_col, f64(1.0e-30))) - HISTOGRAM_LOG_LOW) / HISTOGRAM_LOG_SPAN * f64(HISTOGRAM_BINS)
    bin = wp.clamp(int(wp.floor(position)), 0, HISTOGRAM_BINS - 1)
    wp.atomic_add(stats.v_col_histogram, chain, bin, 1)
    slot = wp.atomic_add(stats.event_count, chain, 1)
    if slot < stats.event_time.shape[1]:
        stats.event_time[chain, slot] = t
        stats.event_pair[chain, slot] = pair
        stats.event_v_back[chain, slot] = v_back
        stats.event_v_front[chain, slot] = v_front


@wp.kernel
def resolve_pairs(layout: ChainLayout, floes: Floes, stats: PairStatistics, clock: wp.array(dtype=wp.int32),
                  dt: wp.float64, pairs: wp.array(dtype=wp.int32), first_round: int):
    """One pass of contact resolution over the pairs of one parity, given by their back floes
    ``pairs`` (no two share a floe); launch with dim = len(pairs)."""
    f = pairs[wp.tid()]
    j, wrap, _parity = pair_of(layout, f)
    if j < 0:
        return
    chain = layout.floe_chain[f]
    pair = f - layout.floe_offset[chain]
    m_back = floes.mass[f]
    m_front = floes.mass[j]
    reduced_mass = m_back * m_front / (m_back + m_front)
    restitution = layout.restitution[chain]
    t_end = f64(clock[0] + 1) * dt
    x_back = floes.position[f]
    x_front = floes.position[j] + wrap
    v_back = floes.velocity[f]
    v_front = floes.velocity[j]
    gap = (x_front - floes.half_extent[j]) - (x_back + floes.half_extent[f])

    if layout.contact[chain] == CONTACT_SOFT:
        if first_round == 0:
            return
        overlap = -gap
        if overlap > f64(0.0):
            closing = v_back - v_front
            if stats.in_contact[f] == 0:
                # Counted as one collision when the pair enters contact; its energy loss is the
                # dashpot work below, so the restitution term is zeroed (ε = 1).
                record_collision(stats, chain, f, pair, t_end, v_back, v_front, reduced_mass, f64(1.0))
            stats.in_contact[f] = 1
            push = wp.max(layout.stiffness[chain] * overlap + layout.damping[chain] * closing, f64(0.0)) * dt
            floes.velocity[f] = v_back - push / m_back
            floes.velocity[j] = v_front + push / m_front
            # Work of the dashpot over the step is the energy the soft contact dissipates.
            stats.dissipated[f] = stats.dissipated[f] + layout.damping[chain] * closing * closing * dt
            stats.max_overlap[f] = wp.max(stats.max_overlap[f], overlap)
        else:
            stats.in_contact[f] = 0
        return

    if gap < f64(0.0) and v_back > v_front:
        theta = f64(1.0)
        if first_round == 1 and floes.touched[f] == 0 and floes.touched[j] == 0:
            gap_start = (floes.position_start[j] + wrap - floes.half_extent_start[j]) - (
                floes.position_start[f] + floes.half_extent_start[f])
            if gap_start > f64(0.0):
                theta = gap_start / (gap_start - gap)
        # State at the time of impact, linear within the step, then the impulse (Eq. 12).
        xs_back = floes.position_start[f]
        xs_front = floes.position_start[j] + wrap
        vs_back = floes.velocity_start[f]
        vs_front = floes.velocity_start[j]
        vc_back = v_back
        vc_front = v_front
        if theta < f64(1.0):
            vc_back = vs_back + theta * (v_back - vs_back)
            vc_front = vs_front + theta * (v_front - vs_front)
        after_back, after_front = collision_velocities(vc_back, vc_front, m_back, m_front, restitution)
        if f64(0.5) * (vc_back - vc_front) >= RESTING_SPEED:
            record_collision(stats, chain, f, pair, t_end - (f64(1.0) - theta) * dt, vc_back, vc_front, reduced_mass, restitution)
        if theta < f64(1.0):
            # Fly the rest of the step with the post-collision velocities and the free accelerations.
            remaining = (f64(1.0) - theta) * dt
            a_back = (v_back - vs_back) / dt
            a_front = (v_front - vs_front) / dt
            xc_back = xs_back + theta * (x_back - xs_back)
            xc_front = xs_front + theta * (x_front - xs_front)
            floes.position[f] = xc_back + after_back * remaining + f64(0.5) * a_back * remaining * remaining
            floes.position[j] = xc_front + after_front * remaining + f64(0.5) * a_front * remaining * remaining - wrap
            after_back = after_back + a_back * remaining
            after_front = after_front + a_front * remaining
        floes.velocity[f] = after_back
        floes.velocity[j] = after_front
        floes.touched[f] = 1
        floes.touched[j] = 1
        new_gap = (floes.position[j] + wrap - floes.half_extent[j]) - (floes.position[f] + floes.half_extent[f])
        stats.max_overlap[f] = wp.max(stats.max_overlap[f], -new_gap)
    elif gap < f64(0.0):
        stats.max_overlap[f] = wp.max(stats.max_overlap[f], -gap)


@wp.kernel
def count_unresolved(layout: ChainLayout, floes: Floes, stats: PairStatistics):
    """Count pairs of hard-contact chains still overlapping and approaching after the passes."""
    f = wp.tid()
    j, wrap, _parity = pair_of(layout, f)
    if j < 0:
        return
    chain = layout.floe_chain[f]
    if layout.contact[chain] != CONTACT_HARD:
        return
    gap = (floes.position[j] + wrap - floes.half_extent[j]) - (floes.position[f] + floes.half_extent[f])
    if gap < f64(-1.0e-12) and floes.velocity[f] > floes.velocity[j]:
        wp.atomic_add(stats.unresolved, chain, 1)


@wp.kernel
def tick(clock: wp.array(dtype=wp.int32)):
    """Advance the device step counter (time = step × dt), so a captured graph can replay steps."""
    clock[0] = clock[0] + 1
