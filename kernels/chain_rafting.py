"""Rafting in a chain (``kernels.chain``, phase 3): a new hard contact of floes without barriers is
classified by the two-disk edge test with both floes posed on the surface (``classify_chain_contact``,
``kernels.rafting``), and a rafted pair slides with a Coulomb friction impulse per step until its
overlap returns to zero (``raft_pair``)."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_sea import floe_draft, surface_at
from .chain_state import ChainLayout, ChainSea, Floes, inertia, mark_region, pair_gap, previous_floe
from .chain_statistics import PairStatistics
from .rafting import CONTACT_COLLISION, RAFT_BACK_ON_TOP, contact_kind, floe_corners, raft_normal_force

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


@wp.func
def classify_chain_contact(sea: ChainSea, layout: ChainLayout, floes: Floes, row: int, f: int, j: int,
                           wrap: wp.float64, chain: int, t: wp.float64):
    """The kind of the contact of pair (f, j) in state row at time t (``rafting.contact_kind``): each
    floe posed on the surface (heave η, tilt ∂η/∂x at its centre, as the two-disk model's slope
    forcing, for either forcing), f's front face against j's back face."""
    x_back = floes.position[row, f]
    x_front = floes.position[row, j] + wrap
    heave_back, slope_back = surface_at(sea, chain, x_back, t)
    heave_front, slope_front = surface_at(sea, chain, x_front, t)
    thickness = layout.thickness[chain]
    _bb, _bt, front_bottom, front_top = floe_corners(x_back, heave_back, slope_back, floes.diameter[f], thickness,
                                                     floe_draft(sea, floes, chain, f))
    back_bottom, back_top, _fb, _ft = floe_corners(x_front, heave_front, slope_front, floes.diameter[j], thickness,
                                                   floe_draft(sea, floes, chain, j))
    return contact_kind(front_bottom, front_top, back_bottom, back_top)


@wp.func
def raft_pair(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, f: int, j: int,
              wrap: wp.float64, chain: int, gravity: wp.float64):
    """One step of a rafted pair (f, j): rafting ends where the relative surge has parted the floes
    (overlap back to zero); else the Coulomb friction of the rider's weight on the overlap,
    N = m g min(L / D, 1) (``rafting.raft_normal_force``), as one impulse over the step, at most
    μ N dt and at most what stops the pair's relative motion (Coulomb's stick, exact at the step:
    time-stepping friction as Stewart & Trinkle 1996). Its kinetic-energy loss, J Δv − ½ J² (1/I_b
    + 1/I_f), is booked with the contacts' dissipation; the floes' neighbours are marked."""
    row = 1 - step % 2
    gap = pair_gap(floes, row, f, j, wrap)
    if gap >= f64(0.0):
        floes.raft_state[f] = CONTACT_COLLISION
        return
    rider = f
    if floes.raft_state[f] != RAFT_BACK_ON_TOP:
        rider = j
    normal = raft_normal_force(floes.mass[rider], gravity, -gap, floes.diameter[rider])
    limit = layout.raft_friction[chain] * normal * dt
    m_back = inertia(layout, floes, chain, f)
    m_front = inertia(layout, floes, chain, j)
    v_back = floes.velocity[row, f]
    v_front = floes.velocity[row, j]
    slip = v_back - v_front
    stopping = slip * m_back * m_front / (m_back + m_front)  # the impulse that ends the relative motion
    impulse = wp.clamp(stopping, -limit, limit)
    if -gap >= wp.min(floes.diameter[f], floes.diameter[j]) and slip > f64(0.0):
        # Stacked: one floe lies wholly on the other. A chain in a line cannot let it pass over, so
        # the pair stops closing there (a plastic stop), counted in raft_stops.
        impulse = stopping
        stats.raft_stops[f] = stats.raft_stops[f] + 1
    floes.velocity[row, f] = v_back - impulse / m_back
    floes.velocity[row, j] = v_front + impulse / m_front
    if f64(step) * dt >= layout.average_start[chain]:
        stats.dissipated[f] = stats.dissipated[f] + impulse * slip - f64(0.5) * impulse * impulse * (
            f64(1.0) / m_back + f64(1.0) / m_front)
        stats.raft_steps[f] = stats.raft_steps[f] + 1
    floes.touched[f] = step + 1
    floes.touched[j] = step + 1
    mark_region(floes, previous_floe(layout, f), step + 1)
    mark_region(floes, j, step + 1)
