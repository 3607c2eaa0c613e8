"""Long 1D chains of floes: neighbours collide through per-pair kernels.

Each floe obeys Eq. 5 at its own position (slope sliding, drag, optional mooring) plus the
sigmoid drift force of Eq. 15, under a sea that is a sum of components (one for a regular
wave, many for a JONSWAP sea), optionally attenuated along x. This module holds the step's
kernels; each process has its file: the chains' parameters and state (``chain_state``), the sea
(``chain_sea``), a floe among its neighbours under the pair forcing (``chain_pair``), the free
flight (``chain_flight``), contacts (``chain_contacts``), rafting
(``chain_rafting``), clusters (``chain_clusters``) and what a chain records (``chain_statistics``).
A step is:

1. ``advance_regular_floes`` / ``advance_spectral_floes`` / ``advance_spectral_pair_floes``:
   fixed-step RK4 of every floe's free motion (no contact), one kernel per kind of sea (and, in a
   sea of many components, for the pair forcing's chains). The state is double-buffered, shape
   (2, floe_count): row ``step % 2`` holds the state at the start of the step and is left
   untouched, the other row receives the end of the step. A thread takes a run of floes (one
   on a GPU) and classifies the pairs inside its run;
2. ``detect_contacts``: classifies the other pairs. Classifying marks the region (a run of
   ``REGION_FLOES`` consecutive floes) of a pair that overlaps while approaching (or, for soft
   contact, overlaps or was in contact);
3. ``resolve_pairs``: hard contact by restitution (Eqs. 11–12 for unequal masses) in passes
   over the pairs of one parity at a time, so that no floe is touched by two threads at once
   (deterministic and race-free); the first contact of an untouched pair is moved back to its
   time of impact inside the step. A contact slower than the chain's resting speed is plastic
   (ε = 0: the pair moves as one until the forces pull it apart), and the overlap the free flight
   left is removed, so that a floe pressed against its neighbour by the sea rests in contact in
   finite work instead of bouncing ever less (inelastic collapse). Or a spring–dashpot contact
   (Shen & Ackley 1991), integrated over the step in sub-steps of its own time scale. Only marked
   regions are visited; a resolution marks the regions of the two neighbouring pairs, whose floes
   it changed, so a skipped pair is one that no pass could change: the result is the same bits as
   visiting every pair;
4. ``find_clusters`` and ``solve_clusters``: a pair still overlapping and approaching after the
   passes belongs to a cluster (a run of overlapping pairs) that the passes could not settle; each
   cluster is solved exactly by one thread, by sequential impulses over its pairs in alternating
   directions until no pair approaches (bounded by the cluster's length; a cluster left
   approaching is counted in ``unresolved``). Every step thus ends with no pair overlapping while
   approaching.

Marks and the "touched" flags are step stamps (step + 1), so nothing is cleared between steps.
Most floe-steps thus cost one RK4 and one read of the pair's edges; this matters because the
GPU run is bound by memory traffic, not arithmetic.

All floes of all chains are flattened into one set of arrays (struct of arrays); a chain is a
contiguous run of floes. Units SI; positions of floe centres [m], velocities [m/s].
"""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_clusters import find_cluster, solve_cluster
from .chain_contacts import classify_pair, detect_pair, resolve_pair, unresolved_pair
from .chain_flight import free_flight_pair, free_flight_potential, free_flight_regular, free_flight_spectral
from .chain_pair import follow_mean_gap, neighbour_brackets, pair_floe_forcing, spectral_pair_drift
from .chain_sea import floe_draft, surface_at
from .chain_state import (ChainLayout, ChainSea, FORCING_PAIR, FORCING_POTENTIAL, FORCING_SLOPE, Floes, NeighbourBrackets,
                          REGION_FLOES, floe_forcing, pair_of)
from .chain_statistics import PairStatistics, accumulate_power
from .rafting import edge_water

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


def _advance_floes_kernel(many_components: bool, pair: bool = False):
    """The RK4 kernel for the floes of one kind of sea (one component, or many) and, in a sea of
    many components, of the pair forcing or not: three kernels, so that the one-component kernel
    keeps the few registers it needs on a GPU, and the many-component one of the other forcings
    does not hold what the pair forcing's per-component interaction needs."""

    def advance_floes(sea: ChainSea, layout: ChainLayout, floes: Floes, stats: PairStatistics,
                      clock: wp.array(dtype=wp.int32), dt: wp.float64, floes_per_thread: int, energy_flows: int):
        """One RK4 step of the free motion of the floes of this kernel's kind of sea, from state row
        step % 2 into the other row. Each thread advances a run of ``floes_per_thread`` floes (1 on a
        GPU; a long run on a CPU core amortises the per-thread cost of the arguments) and classifies
        the pairs inside its run as ``detect_contacts`` does, from the values it holds; launch with
        dim = ceil(floe_count / run). Floes of a held chain stay where they are (V = 0). energy_flows = 0
        skips the energy accumulators (``accumulate_power``), half of this kernel's memory traffic."""
        step = clock[0]
        start = step % 2
        end = 1 - start
        t = f64(step) * dt
        first = wp.tid() * floes_per_thread
        back_chain = int(-1)
        back_v = f64(0.0)
        back_edge = f64(0.0)
        for f in range(first, wp.min(first + floes_per_thread, floes.mass.shape[0])):
            chain = layout.floe_chain[f]
            if (sea.component_count[chain] > 1) != wp.static(many_components):
                continue
            if wp.static(many_components):
                if (sea.forcing_model[chain] == FORCING_PAIR) != wp.static(pair):
                    continue
            if floes.contact_stamp[f] == step:
                stats.floe_contact_steps[f] = stats.floe_contact_steps[f] + 1
            x = floes.position[start, f]
            v = floes.velocity[start, f]
            forcing = floe_forcing(layout, floes, sea, chain, f)
            forcing.mean_time = t
            if wp.static(many_components):
                # No neighbours (all zero) for the potential forcing's sums; the pair forcing's
                # interaction of each component at its own kD, at the two brackets found here.
                brackets = NeighbourBrackets()
                if wp.static(pair):
                    brackets = neighbour_brackets(sea, layout, floes, chain, f, start)
                    forcing.pair_drift = spectral_pair_drift(sea, forcing, chain, brackets, x, t)
            if wp.static(not many_components):
                if forcing.forcing_model == FORCING_PAIR:
                    forcing = pair_floe_forcing(sea, layout, floes, forcing, chain, f, start, x, t)
            x_new = f64(0.0)
            v_new = f64(0.0)
            half_extent = f64(0.0)
            slope = f64(0.0)
            water = f64(0.0)
            if wp.static(pair):
                x_new, v_new, half_extent, slope, water = free_flight_pair(sea, forcing, floes, chain, f, t, x, v, dt,
                                                                           brackets)
            if wp.static(many_components and not pair):
                if forcing.forcing_model == FORCING_POTENTIAL:
                    x_new, v_new, half_extent, slope, water = free_flight_potential(sea, forcing, floes, chain, f, t,
                                                                                    x, v, dt, brackets)
                else:
                    x_new, v_new, half_extent, slope, water = free_flight_spectral(sea, forcing, floes, chain, f, t,
                                                                                   x, v, dt)
            if wp.static(not many_components):
                x_new, v_new, half_extent, slope, water = free_flight_regular(sea, forcing, floes, chain, f, t, x, v, dt)
            if layout.held[chain] != 0:
                x_new = x
                v_new = f64(0.0)
            if forcing.forcing_model != FORCING_SLOPE:
                # The running mean the radiation damping is measured from, fed the step's mean velocity.
                weight = f64(1.0) - wp.exp(-dt / forcing.radiation_memory)
                floes.mean_velocity[f] = forcing.mean_velocity + weight * ((x_new - x) / dt - forcing.mean_velocity)
                if forcing.forcing_model == FORCING_PAIR:
                    follow_mean_gap(layout, floes, f, start, end, weight)
                    floes.drift_force[f] = forcing.pair_drift
            if energy_flows != 0 and t >= layout.average_start[chain]:
                booked = int(1)
                if t - dt < layout.average_start[chain]:
                    booked = int(0)
                    stretch = x - forcing.rest_position
                    # Kinetic energy with the added mass: Eq. 5 is m (1 + c_m) Ẍ = F.
                    stats.start_energy[f] = f64(0.5) * v * v / forcing.inverse_inertia + f64(0.5) * forcing.K * stretch * stretch
                # Row ``end`` still holds the last step's start.
                accumulate_power(sea, forcing, stats, chain, f, t, x, v, slope, water, dt, x - floes.position[end, f], booked)
                floes.free_force[f] = (v_new - v) / (dt * forcing.inverse_inertia)
            floes.position[end, f] = x_new
            floes.velocity[end, f] = v_new
            floes.half_extent[end, f] = half_extent
            if chain == back_chain:
                classify_pair(layout, floes, stats, f - 1, f, chain, step, (x_new - half_extent) - back_edge, back_v, v_new)
            back_chain = chain
            back_v = v_new
            back_edge = x_new + half_extent

    name = "advance_spectral_pair_floes" if pair else ("advance_spectral_floes" if many_components else "advance_regular_floes")
    return wp.kernel(advance_floes, name=name)


advance_regular_floes = _advance_floes_kernel(False)
advance_spectral_floes = _advance_floes_kernel(True)
advance_spectral_pair_floes = _advance_floes_kernel(True, pair=True)


@wp.kernel
def detect_contacts(layout: ChainLayout, floes: Floes, stats: PairStatistics, clock: wp.array(dtype=wp.int32),
                    back_floes: wp.array(dtype=wp.int32), listed: int):
    """Classify the pairs that the RK4 kernels could not: each pair whose floes lie in two runs
    (every pair when a run is one floe). listed = 1: the pairs are given by their back floes
    ``back_floes``, launch with dim = len(back_floes); listed = 0: launch with dim = floe count."""
    f = wp.tid()
    if listed != 0:
        f = back_floes[f]
    detect_pair(layout, floes, stats, f, clock[0])


@wp.kernel
def resolve_pairs(sea: ChainSea, layout: ChainLayout, floes: Floes, stats: PairStatistics,
                  clock: wp.array(dtype=wp.int32), dt: wp.float64, parity: int, first_round: int,
                  regions_per_thread: int):
    """One pass of contact resolution over the pairs of one parity (``pair_of``: no two share a
    floe), in marked regions only; each thread takes a run of regions; launch with
    dim = ceil(region count / run)."""
    step = clock[0]
    floe_count = floes.mass.shape[0]
    first = wp.tid() * regions_per_thread
    for region in range(first, wp.min(first + regions_per_thread, floes.active_region.shape[0])):
        if floes.active_region[region] == step + 1:
            for f in range(region * REGION_FLOES, wp.min((region + 1) * REGION_FLOES, floe_count)):
                j, _wrap, pair_parity = pair_of(layout, f)
                if j >= 0 and pair_parity == parity:
                    resolve_pair(sea, layout, floes, stats, step, dt, f, first_round)


@wp.kernel
def find_clusters(layout: ChainLayout, floes: Floes, clock: wp.array(dtype=wp.int32), regions_per_thread: int):
    """Record the cluster of every hard-contact pair still overlapping and approaching after the
    passes (only marked regions can hold one); each thread takes a run of regions."""
    step = clock[0]
    row = 1 - step % 2
    floe_count = floes.mass.shape[0]
    first = wp.tid() * regions_per_thread
    for region in range(first, wp.min(first + regions_per_thread, floes.active_region.shape[0])):
        if floes.active_region[region] == step + 1:
            for f in range(region * REGION_FLOES, wp.min((region + 1) * REGION_FLOES, floe_count)):
                if unresolved_pair(layout, floes, row, f):
                    find_cluster(layout, floes, f, step)


@wp.kernel
def solve_clusters(layout: ChainLayout, floes: Floes, stats: PairStatistics, clock: wp.array(dtype=wp.int32),
                   dt: wp.float64, regions_per_thread: int):
    """Solve each cluster ``find_clusters`` recorded, one thread per cluster (by the region of its
    first floe); each thread takes a run of regions."""
    step = clock[0]
    floe_count = floes.mass.shape[0]
    first = wp.tid() * regions_per_thread
    for region in range(first, wp.min(first + regions_per_thread, floes.cluster_region.shape[0])):
        if floes.cluster_region[region] == step + 1:
            for s in range(region * REGION_FLOES, wp.min((region + 1) * REGION_FLOES, floe_count)):
                if floes.cluster_start[s] == step + 1:
                    solve_cluster(layout, floes, stats, step, dt, s)


@wp.kernel
def sample_overwash(sea: ChainSea, layout: ChainLayout, floes: Floes, stats: PairStatistics,
                    clock: wp.array(dtype=wp.int32), dt: wp.float64):
    """Every overwash_stride steps from average_start on, count floe f's sample as overwashed where
    the water at either edge, x ± the pitched half extent, rises over the floe's plane (posed on the
    surface, ``surface_at``) by more than its freeboard T − d, plus the barrier's height with
    barriers (Skene et al. 2015; ``rafting.edge_water``); launch with dim = floe count."""
    f = wp.tid()
    step = clock[0]
    chain = layout.floe_chain[f]
    t = f64(step) * dt
    if step % layout.overwash_stride[chain] != 0 or t < layout.average_start[chain]:
        return
    row = step % 2
    x = floes.position[row, f]
    half = floes.half_extent[row, f]
    heave, slope = surface_at(sea, chain, x, t)
    back, _s_back = surface_at(sea, chain, x - half, t)
    front, _s_front = surface_at(sea, chain, x + half, t)
    water = edge_water(back, front, heave, slope, half)
    freeboard = layout.thickness[chain] - floe_draft(sea, floes, chain, f)
    if layout.edge_barrier[chain] != 0:
        freeboard = freeboard + layout.barrier_height[chain]
    if water > freeboard:
        stats.overwash_samples[f] = stats.overwash_samples[f] + 1


@wp.kernel
def mark_every_region(floes: Floes, clock: wp.array(dtype=wp.int32)):
    """Mark every region for this step's passes (a check that skipping regions changes nothing)."""
    floes.active_region[wp.tid()] = clock[0] + 1


@wp.kernel
def tick(clock: wp.array(dtype=wp.int32)):
    """Advance the device step counter (time = step × dt), so a captured graph can replay steps."""
    clock[0] = clock[0] + 1
