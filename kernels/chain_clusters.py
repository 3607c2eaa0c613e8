"""Clusters of a chain (``kernels.chain``, phase 4): a run of pairs still overlapping and approaching
after the contact passes, found from its first pair and solved by one thread exactly: sequential
impulses over its pairs in alternating directions, then a plastic solve and position sweeps, until
no pair approaches."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_contacts import overlapping, plastic_below, separate
from .chain_state import ChainLayout, Floes, REGION_FLOES, inertia, pair_of, previous_floe
from .chain_statistics import PairStatistics, record_contact
from .contact import collision_velocities

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


# Restitution sweeps over a cluster before its exact plastic solve; position sweeps that remove its
# overlaps.
CLUSTER_RESTITUTION_SWEEPS = wp.constant(2)
# Relative speed [m/s] below which a pair is not approaching in the final check of a cluster.
APPROACH_TOLERANCE = wp.constant(f64(1.0e-12))
CLUSTER_POSITION_SWEEPS = wp.constant(4)


@wp.func
def find_cluster(layout: ChainLayout, floes: Floes, f: int, step: int):
    """For an unresolved pair f: the cluster of overlapping pairs around it, from positions only,
    recorded at its first floe s (cluster_start = step + 1, cluster_end = its last pair's back floe)
    and s's region (cluster_region), where ``solve_clusters`` finds it. Every pair of a cluster
    finds the same first and last floe; a periodic chain overlapping all round starts at its first."""
    stamp = step + 1
    row = 1 - step % 2
    chain = layout.floe_chain[f]
    count = layout.floe_count[chain]
    s = f
    walked = int(0)
    whole = bool(False)
    while walked < count:
        back = previous_floe(layout, s)
        if back < 0 or not overlapping(layout, floes, row, back):
            break
        s = back
        walked += 1
    if walked >= count:
        whole = True
    e = f
    walked = int(0)
    while walked < count and not whole:
        j, _wrap, _parity = pair_of(layout, e)
        if j < 0 or j == s or not overlapping(layout, floes, row, j):
            break
        e = j
        walked += 1
    if whole:
        s = layout.floe_offset[chain]
        e = s + count - 1
    floes.cluster_start[s] = stamp
    floes.cluster_end[s] = e
    floes.cluster_region[s // REGION_FLOES] = stamp


@wp.func
def impulse_cluster_pair(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, p: int):
    """One sequential impulse on pair p of a cluster if it approaches; returns whether it did."""
    j, _wrap, _parity = pair_of(layout, p)
    row = 1 - step % 2
    v_back = floes.velocity[row, p]
    v_front = floes.velocity[row, j]
    if v_back <= v_front:
        return False
    chain = layout.floe_chain[p]
    m_back = floes.mass[p]
    m_front = floes.mass[j]
    restitution = plastic_below(layout, chain, v_back, v_front)
    after_back, after_front = collision_velocities(v_back, v_front, m_back, m_front, restitution)
    inflate = f64(1.0) + layout.c_m[chain]
    record_contact(layout, stats, chain, p, p - layout.floe_offset[chain], step, f64(step + 1) * dt, v_back, v_front,
                   inflate * m_back * m_front / (m_back + m_front), restitution, inflate * m_back * (v_back - after_back), 1)
    floes.velocity[row, p] = after_back
    floes.velocity[row, j] = after_front
    return True


@wp.func
def cluster_floe(layout: ChainLayout, s: int, k: int):
    """The k-th floe of the cluster that starts at floe s (wrapping round a periodic chain)."""
    chain = layout.floe_chain[s]
    first = layout.floe_offset[chain]
    return first + (s - first + k) % layout.floe_count[chain]


@wp.func
def plastic_cluster(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, s: int,
                    pairs: int):
    """The exact plastic solve of the cluster of ``pairs`` pairs starting at floe s: the velocities
    closest to the present ones (in kinetic energy) with no pair approaching, which perfectly
    inelastic impulses give: adjacent groups of floes whose back group is faster merge into one
    group at their common centre-of-mass velocity, until the velocities do not decrease along the
    cluster (pool-adjacent-violators, exact in O(n) with the floes' masses as weights). The
    impulse through each pair is the momentum that crossed it; the kinetic energy lost is booked
    on the cluster's first pair."""
    row = 1 - step % 2
    chain = layout.floe_chain[s]
    top = int(-1)
    for k in range(pairs + 1):
        f = cluster_floe(layout, s, k)
        floes.velocity_before[f] = floes.velocity[row, f]
        mass = floes.mass[f]
        momentum = mass * floes.velocity[row, f]
        start = k
        merging = bool(True)
        while merging and top >= 0:
            g = cluster_floe(layout, s, top)
            if floes.block_momentum[g] * mass > momentum * floes.block_mass[g]:
                mass = mass + floes.block_mass[g]
                momentum = momentum + floes.block_momentum[g]
                start = top
                top = floes.block_previous[g]
            else:
                merging = bool(False)
        g = cluster_floe(layout, s, start)
        floes.block_mass[g] = mass
        floes.block_momentum[g] = momentum
        floes.block_previous[g] = top
        top = start
    stop = pairs
    while top >= 0:
        g = cluster_floe(layout, s, top)
        velocity = floes.block_momentum[g] / floes.block_mass[g]
        for k in range(top, stop + 1):
            floes.velocity[row, cluster_floe(layout, s, k)] = velocity
        stop = top - 1
        top = floes.block_previous[g]
    lost = f64(0.0)
    crossed = f64(0.0)
    for k in range(pairs + 1):
        f = cluster_floe(layout, s, k)
        before = floes.velocity_before[f]
        after = floes.velocity[row, f]
        lost = lost + f64(0.5) * inertia(layout, floes, chain, f) * (before * before - after * after)
        crossed = crossed + inertia(layout, floes, chain, f) * (before - after)
        if k < pairs and crossed > f64(0.0):
            j = cluster_floe(layout, s, k + 1)
            m_back = inertia(layout, floes, chain, f)
            m_front = inertia(layout, floes, chain, j)
            record_contact(layout, stats, chain, f, f - layout.floe_offset[chain], step, f64(step + 1) * dt, before,
                           floes.velocity_before[j], m_back * m_front / (m_back + m_front), f64(0.0), crossed, 0)
    if f64(step) * dt >= layout.average_start[chain]:
        stats.dissipated[s] = stats.dissipated[s] + lost


@wp.func
def solve_cluster(layout: ChainLayout, floes: Floes, stats: PairStatistics, step: int, dt: wp.float64, s: int):
    """Solve the cluster whose first floe is s so that no pair approaches: CLUSTER_RESTITUTION_SWEEPS
    sweeps of restitution impulses over its pairs (forward, backward), then, if a pair still
    approaches, the exact plastic solve (``plastic_cluster``) — restitution for the collisions, then
    perfectly inelastic contact, as rigid-body solvers do (Guendelman, Bridson & Fedkiw 2003) —
    and its overlaps removed by a few position sweeps. The cluster's floes are its own: clusters are
    separated by pairs that do not overlap, so the threads of two clusters never share a floe."""
    row = 1 - step % 2
    e = floes.cluster_end[s]
    chain = layout.floe_chain[s]
    pairs = int(1)
    p = s
    while p != e and pairs < layout.floe_count[chain]:
        p, _wrap, _parity = pair_of(layout, p)
        pairs += 1
    changed = bool(True)
    sweep = int(0)
    while changed and sweep < CLUSTER_RESTITUTION_SWEEPS:
        changed = bool(False)
        if sweep % 2 == 0:
            p = s
            for _k in range(pairs):
                if impulse_cluster_pair(layout, floes, stats, step, dt, p):
                    changed = bool(True)
                p, _wrap, _parity = pair_of(layout, p)
        else:
            p = e
            for _k in range(pairs):
                if impulse_cluster_pair(layout, floes, stats, step, dt, p):
                    changed = bool(True)
                p = previous_floe(layout, p)
        sweep += 1
    if changed:
        count = layout.floe_count[chain]
        if pairs < count:
            plastic_cluster(layout, floes, stats, step, dt, s, pairs)
        else:
            # A periodic chain in contact all round: opened at its most separating pair, solved as
            # that line, and, if the opening pair then approaches, moved as one at its mean velocity.
            cut = s
            widest = f64(-1.0e300)
            p = s
            for _k in range(count):
                j, _wrap, _parity = pair_of(layout, p)
                opening = floes.velocity[row, j] - floes.velocity[row, p]
                if opening > widest:
                    widest = opening
                    cut = p
                p = j
            start, _wrap, _parity = pair_of(layout, cut)
            plastic_cluster(layout, floes, stats, step, dt, start, count - 1)
            if floes.velocity[row, cut] > floes.velocity[row, start]:
                momentum = f64(0.0)
                mass = f64(0.0)
                energy = f64(0.0)
                p = s
                for _k in range(count):
                    momentum = momentum + floes.mass[p] * floes.velocity[row, p]
                    mass = mass + floes.mass[p]
                    energy = energy + f64(0.5) * inertia(layout, floes, chain, p) * floes.velocity[row, p] * floes.velocity[row, p]
                    p, _wrap, _parity = pair_of(layout, p)
                common = momentum / mass
                p = s
                for _k in range(count):
                    energy = energy - f64(0.5) * inertia(layout, floes, chain, p) * common * common
                    floes.velocity[row, p] = common
                    p, _wrap, _parity = pair_of(layout, p)
                if f64(step) * dt >= layout.average_start[chain]:
                    stats.dissipated[s] = stats.dissipated[s] + energy
    for position_sweep in range(CLUSTER_POSITION_SWEEPS):
        p = s
        for _k in range(pairs):
            j, wrap, _parity = pair_of(layout, p)
            separate(layout, floes, stats, step, dt, row, p, j, wrap)
            p = j
    approaching = bool(False)
    p = s
    for _k in range(pairs):
        j, _wrap, _parity = pair_of(layout, p)
        # Round-off of the groups' mean velocities can leave neighbours 1 ulp apart.
        if floes.velocity[row, p] - floes.velocity[row, j] > APPROACH_TOLERANCE:
            approaching = bool(True)
        p = j
    if approaching:
        wp.atomic_add(stats.unresolved, chain, 1)
