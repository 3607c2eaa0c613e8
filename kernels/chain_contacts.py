"""Contacts between neighbouring floes of a chain (``kernels.chain``, phases 2-3): classifying a pair
(overlapping while approaching, marking its region), its resolution by restitution (Eqs. 11-12 for
unequal masses), the plastic contact of slow pairs, the spring-dashpot soft contact, and the
overlap the free flight left removed. A new hard contact of floes without barriers is handed to
``kernels.chain_rafting``."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_rafting import classify_chain_contact, raft_pair
from .chain_state import (CONTACT_HARD, CONTACT_SOFT, ChainLayout, ChainSea, Floes, inertia, mark_region, pair_gap, pair_of,
                          previous_floe)
from .chain_statistics import PairStatistics, record_contact
from .contact import collision_velocities
from .rafting import CONTACT_COLLISION

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


# Sub-steps of the soft contact: SOFT_STEPS_PER_RADIAN per radian of the contact's own oscillation
# (ω = sqrt(k/μ)), so that the symplectic sub-steps resolve it (ω h = 0.2), at most SOFT_MAX_SUBSTEPS.
SOFT_STEPS_PER_RADIAN = wp.constant(f64(20.0))
SOFT_MAX_SUBSTEPS = wp.constant(4096)


@wp.func
def classify_pair(layout: ChainLayout, floes: Floes, stats: PairStatistics, f: int, j: int, chain: int, step: int,
                  gap: wp.float64, v_back: wp.float64, v_front: wp.float64):
    """After the free flight: mark the region of pair f (front floe j; gap [m], velocities [m/s]) if it
    overlaps while approaching (soft contact: overlaps or was in contact), else record an overlap
    without approach; an overlap stamps both floes as in contact this step."""
    if floes.raft_state[f] != CONTACT_COLLISION:
        # A rafted pair feels its friction in every step's passes (``raft_pair``).
        mark_region(floes, f, step + 1)
        return
    if gap < f64(0.0):
        floes.contact_stamp[f] = step + 1
        floes.contact_stamp[j] = step + 1
    if layout.contact[chain] == CONTACT_SOFT:
        if gap < f64(0.0) or stats.in_contact[f] != 0:
            mark_region(floes, f, step + 1)
        return
    if gap < f64(0.0):
        if v_back > v_front:
            mark_region(floes, f, step + 1)
        else:
            stats.max_overlap[f] = wp.max(stats.max_overlap[f], -gap)


@wp.func
def detect_pair(layout: ChainLayout, floes: Floes, stats: PairStatistics, f: int, step: int):
    """``classify_pair`` for pair f from the state arrays."""
    j, wrap, _parity = pair_of(layout, f)
    if j < 0:
        return
    row = 1 - step % 2
    classify_pair(layout, floes, stats, f, j, layout.floe_chain[f], step, pair_gap(floes, row, f, j, wrap),
                  floes.velocity[row, f], floes.velocity[row, j])


@wp.func
def separate(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, row: int, f: int,
             j: int, wrap: wp.float64):
    """Remove the overlap of pair (f, j) in state row by moving both floes apart along the line,
    in inverse proportion to their masses (the centre of mass stays): a resting contact's free
    flight pushes the floes into each other by ½ |Δa| dt² a step, which must not build up.

    The energy books stay exact: the free flight gave the pair the relative kinetic energy that
    the plastic impulse then dissipates, ½ μ (Δa dt)², and the work of every force on the floes
    (the sea's over their actual displacement, the moorings' through their stored energy) follows
    them to where they are moved here; the work of those forces over this move, F_f Δx_f + F_j Δx_j
    (negative: the free flight's forces pressed the floes together), is returned to the pair's
    dissipation, so that a resting contact dissipates nothing."""
    gap = pair_gap(floes, row, f, j, wrap)
    if gap < f64(0.0):
        m_back = floes.mass[f]
        m_front = floes.mass[j]
        total = m_back + m_front
        shift_back = gap * m_front / total
        shift_front = -gap * m_back / total
        floes.position[row, f] = floes.position[row, f] + shift_back
        floes.position[row, j] = floes.position[row, j] + shift_front
        if f64(step) * dt >= layout.average_start[layout.floe_chain[f]]:
            stats.dissipated[f] = stats.dissipated[f] + floes.free_force[f] * shift_back + floes.free_force[j] * shift_front


@wp.func
def plastic_below(layout: ChainLayout, chain: int, v_back: wp.float64, v_front: wp.float64):
    """The restitution of a hard contact at these velocities: the chain's ε, or 0 below its resting
    speed (the pair then moves as one until the forces pull it apart)."""
    if f64(0.5) * (v_back - v_front) < layout.plastic_speed[chain]:
        return f64(0.0)
    return layout.restitution[chain]


@wp.func
def soft_contact(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, f: int, j: int,
                 wrap: wp.float64, chain: int, pair: int):
    """Spring–dashpot contact of pair (f, j) over the step (Shen & Ackley 1991): the correction to the
    pair's free relative motion, μ r̈ = max(k δ + c δ̇, 0) with δ = −r the overlap, is integrated in
    sub-steps of the contact's own time scale (symplectic Euler, ω h ≤ 0.2 with ω = sqrt(k/μ)) from
    the free flight's gap at the step's start and end, then shared between the floes by their
    masses (momentum kept). The energy it dissipates is booked from the pair's relative motion."""
    start = step % 2
    row = 1 - start
    gap_end = pair_gap(floes, row, f, j, wrap)
    gap_start = pair_gap(floes, start, f, j, wrap)
    if gap_end >= f64(0.0) and gap_start >= f64(0.0):
        stats.in_contact[f] = 0
        return
    m_back = inertia(layout, floes, chain, f)
    m_front = inertia(layout, floes, chain, j)
    reduced_mass = m_back * m_front / (m_back + m_front)
    stiffness = layout.contact_stiffness[chain]
    damping = layout.contact_damping[chain]
    omega = wp.sqrt(stiffness / reduced_mass)
    count = wp.clamp(int(wp.ceil(dt * omega * SOFT_STEPS_PER_RADIAN)), 1, SOFT_MAX_SUBSTEPS)
    if damping > f64(0.0):
        count = wp.clamp(wp.max(count, int(wp.ceil(f64(2.0) * dt * damping / reduced_mass))), 1, SOFT_MAX_SUBSTEPS)
    h = dt / f64(count)
    free_speed = (gap_end - gap_start) / dt
    correction = f64(0.0)
    correction_speed = f64(0.0)
    touched = int(0)
    v_back = floes.velocity[row, f]
    v_front = floes.velocity[row, j]
    for n in range(count):
        # Symplectic Euler on the correction: the force at the sub-step's start, then the position.
        gap = gap_start + free_speed * f64(n) * h + correction
        if gap < f64(0.0):
            touched = int(1)
            opening = free_speed + correction_speed
            force = wp.max(-stiffness * gap - damping * opening, f64(0.0))
            correction_speed = correction_speed + force / reduced_mass * h
        correction = correction + correction_speed * h
    if touched == 0:
        stats.in_contact[f] = 0
        return
    if stats.in_contact[f] == 0:
        # Counted once as the pair enters contact; its energy loss is the dashpot work below.
        record_contact(layout, stats, chain, f, pair, step, f64(step + 1) * dt, v_back, v_front, reduced_mass, f64(1.0), f64(0.0), 1)
    stats.in_contact[f] = 1
    floes.position[row, f] = floes.position[row, f] - reduced_mass / m_back * correction
    floes.position[row, j] = floes.position[row, j] + reduced_mass / m_front * correction
    floes.velocity[row, f] = v_back - reduced_mass / m_back * correction_speed
    floes.velocity[row, j] = v_front + reduced_mass / m_front * correction_speed
    if f64(step) * dt >= layout.average_start[chain]:
        # The energy the contact took from the pair's relative motion over the step, less what its
        # spring stores: ½ μ (u_free² − u²) + ½ k (δ_start² − δ_end²). Summed over a contact, from
        # first touch to release, this is exactly the kinetic energy the pair lost.
        speed = free_speed + correction_speed
        overlap_start = wp.max(-gap_start, f64(0.0))
        overlap_end = wp.max(-(gap_end + correction), f64(0.0))
        lost = f64(0.5) * reduced_mass * (free_speed * free_speed - speed * speed) + f64(0.5) * stiffness * (
            overlap_start * overlap_start - overlap_end * overlap_end)
        stats.dissipated[f] = stats.dissipated[f] + lost
        stats.contact_impulse[f] = stats.contact_impulse[f] + reduced_mass * correction_speed
    stats.max_overlap[f] = wp.max(stats.max_overlap[f], -wp.min(gap_end, pair_gap(floes, row, f, j, wrap)))


@wp.func
def resolve_pair(sea: ChainSea, layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64,
                 f: int, first_round: int):
    """Resolve the contact of pair f (back floe f), if any: restitution impulse at the time of impact
    (hard; plastic below the resting speed, the overlap left removed) or the spring–dashpot over
    the step (soft). Floes without barriers: a new contact whose edges pass one above the other
    starts rafting instead (``classify_chain_contact``, no impulse), and a rafted pair gets its
    friction (``raft_pair``, in the first round)."""
    stamp = step + 1
    j, wrap, _parity = pair_of(layout, f)
    if j < 0:
        return
    start = step % 2
    row = 1 - start
    chain = layout.floe_chain[f]
    pair = f - layout.floe_offset[chain]
    if layout.contact[chain] == CONTACT_SOFT:
        if first_round == 1:
            soft_contact(layout, floes, stats, step, dt, f, j, wrap, chain, pair)
        return
    if floes.raft_state[f] != CONTACT_COLLISION:
        if first_round == 1:
            raft_pair(layout, floes, stats, step, dt, f, j, wrap, chain, sea.gravity[chain])
        return
    gap = pair_gap(floes, row, f, j, wrap)
    x_back = floes.position[row, f]
    x_front = floes.position[row, j] + wrap
    v_back = floes.velocity[row, f]
    v_front = floes.velocity[row, j]
    m_back = floes.mass[f]
    m_front = floes.mass[j]
    # The energy and impulse of a contact are those of the floes' inertia m (1 + c_m).
    inflate = f64(1.0) + layout.c_m[chain]
    reduced_mass = inflate * m_back * m_front / (m_back + m_front)
    t_end = f64(stamp) * dt

    # Classified in every round: a floe its other neighbour's impulse just moved may still raft.
    if gap < f64(0.0) and v_back > v_front and layout.edge_barrier[chain] == 0:
        kind = classify_chain_contact(sea, layout, floes, row, f, j, wrap, chain, t_end)
        if kind != CONTACT_COLLISION:
            # Rafting: one edge passes above the other, no impulse; the pair is rafted from here.
            floes.raft_state[f] = kind
            record_contact(layout, stats, chain, f, pair, step, t_end, v_back, v_front, reduced_mass, f64(1.0),
                           f64(0.0), 0)
            stats.rafting_events[f] = stats.rafting_events[f] + 1
            floes.touched[f] = stamp
            floes.touched[j] = stamp
            return
    if gap < f64(0.0) and v_back > v_front:
        theta = f64(1.0)
        if first_round == 1 and floes.touched[f] != stamp and floes.touched[j] != stamp:
            gap_start = pair_gap(floes, start, f, j, wrap)
            if gap_start > f64(0.0):
                theta = gap_start / (gap_start - gap)
        # State at the time of impact, linear within the step, then the impulse (Eq. 12).
        xs_back = floes.position[start, f]
        xs_front = floes.position[start, j] + wrap
        vs_back = floes.velocity[start, f]
        vs_front = floes.velocity[start, j]
        vc_back = v_back
        vc_front = v_front
        if theta < f64(1.0):
            vc_back = vs_back + theta * (v_back - vs_back)
            vc_front = vs_front + theta * (v_front - vs_front)
        restitution = plastic_below(layout, chain, vc_back, vc_front)
        after_back, after_front = collision_velocities(vc_back, vc_front, m_back, m_front, restitution)
        record_contact(layout, stats, chain, f, pair, step, t_end - (f64(1.0) - theta) * dt, vc_back, vc_front,
                       reduced_mass, restitution, inflate * m_back * (vc_back - after_back), 1)
        if theta < f64(1.0):
            # Fly the rest of the step with the post-collision velocities and the free accelerations.
            remaining = (f64(1.0) - theta) * dt
            a_back = (v_back - vs_back) / dt
            a_front = (v_front - vs_front) / dt
            xc_back = xs_back + theta * (x_back - xs_back)
            xc_front = xs_front + theta * (x_front - xs_front)
            floes.position[row, f] = xc_back + after_back * remaining + f64(0.5) * a_back * remaining * remaining
            floes.position[row, j] = xc_front + after_front * remaining + f64(0.5) * a_front * remaining * remaining - wrap
            after_back = after_back + a_back * remaining
            after_front = after_front + a_front * remaining
        floes.velocity[row, f] = after_back
        floes.velocity[row, j] = after_front
        separate(layout, floes, stats, step, dt, row, f, j, wrap)
        floes.touched[f] = stamp
        floes.touched[j] = stamp
        # The neighbouring pairs share a floe that just changed: they need the next passes.
        mark_region(floes, previous_floe(layout, f), stamp)
        mark_region(floes, j, stamp)
        stats.max_overlap[f] = wp.max(stats.max_overlap[f], -pair_gap(floes, row, f, j, wrap))
    elif gap < f64(0.0):
        stats.max_overlap[f] = wp.max(stats.max_overlap[f], -gap)


@wp.func
def unresolved_pair(layout: ChainLayout, floes: Floes, row: int, f: int):
    """Whether hard-contact pair f overlaps while approaching in state row."""
    j, wrap, _parity = pair_of(layout, f)
    if j < 0:
        return False
    if layout.contact[layout.floe_chain[f]] != CONTACT_HARD:
        return False
    if floes.raft_state[f] != CONTACT_COLLISION:
        return False
    return pair_gap(floes, row, f, j, wrap) < f64(-1.0e-12) and floes.velocity[row, f] > floes.velocity[row, j]


@wp.func
def overlapping(layout: ChainLayout, floes: Floes, row: int, f: int):
    """Whether pair f (back floe f) overlaps in state row; a rafted pair's overlap is its own, not
    a contact's (it bounds the clusters)."""
    j, wrap, _parity = pair_of(layout, f)
    if j < 0 or floes.raft_state[f] != CONTACT_COLLISION:
        return False
    return pair_gap(floes, row, f, j, wrap) < f64(0.0)
