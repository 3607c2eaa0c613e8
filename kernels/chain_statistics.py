"""What a chain records (``kernels.chain``): the per-pair, per-floe and per-chain accumulators
(``PairStatistics``), the energy books of the sea's work on each floe (``accumulate_power``), and the
record of one contact (counts, V_col histogram, event log)."""

import warp as wp

from .build_options import MODULE_OPTIONS
from .chain_sea import component_amplitude, sea_scale
from .chain_state import ChainLayout, ChainSea, FORCING_PAIR, FORCING_SLOPE, FloeForcing
from .sliding import sigmoid_ramp
from .waves import sin_cos

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


HISTOGRAM_BINS = wp.constant(64)
# V_col histogram: log-spaced bins from 1e-4 to 1e2 m/s.
HISTOGRAM_LOG_LOW = wp.constant(f64(-4.0))
HISTOGRAM_LOG_SPAN = wp.constant(f64(6.0))


@wp.struct
class PairStatistics:
    """Accumulators of the pair (floe f, its down-wave neighbour), shape (floe_count,), each written
    only by the thread of that pair: collisions (contacts at V_col ≥ resting speed, at most one per
    step), contact_events (contacts that began: an impulse after a step without one), impacts
    (collisions at V_col ≥ impact speed, those within merge_radius of the group's first merged into
    it), impact_group [s] (time of the current group's first impact), pair_stamp (step + 1 of the
    pair's last impulse), v_col_sum [m/s], dissipated energy [J] and contact_impulse [N s] (since
    average_start), max_overlap [m]; per floe: floe_contact_steps (steps the floe spent pushed into a
    neighbour), wave_power [J] (work of the sea's forcing: Σ (F_slope V + F_drag V_w) dt, the energy
    the waves lose), drag_loss [J] (Σ F_drag (V_w − V) dt, dissipated in the water), mooring_loss [J]
    (Σ C V² dt), all since average_start, start_energy [J] (the floe's ½ m V² + ½ K δ² at
    average_start, with the added mass: ½ m (1 + c_m) V² + ½ K δ², so that the energy balance over the
    window closes), wave_force [N] (the sea's force
    on the floe at the last step's start, F_slope + F_drag + F_drift: its work is booked one step later
    over the floe's actual displacement, collisions and all), and component_power [J], shape
    (floe_count, components)
    when the sea's components are resolved (else (1, 1)): each component's share of wave_power;
    per chain: v_col_histogram (chain_count, HISTOGRAM_BINS), unresolved pair-steps, event_count,
    and the event log (chain_count, capacity): time [s], pair, v_back, v_front [m/s]. Rafting, per
    pair: rafting_events (contacts
    that began rafting, counted as contact events and collisions too), raft_steps (steps rafted
    since average_start), raft_stops (steps a stacked pair was stopped from closing); per floe: overwash_samples (overwash samples with water over an edge)."""

    collisions: wp.array(dtype=wp.int32)
    contact_events: wp.array(dtype=wp.int32)
    impacts: wp.array(dtype=wp.int32)
    impact_group: wp.array(dtype=wp.float64)
    pair_stamp: wp.array(dtype=wp.int32)
    v_col_sum: wp.array(dtype=wp.float64)
    dissipated: wp.array(dtype=wp.float64)
    contact_impulse: wp.array(dtype=wp.float64)
    max_overlap: wp.array(dtype=wp.float64)
    in_contact: wp.array(dtype=wp.int32)
    floe_contact_steps: wp.array(dtype=wp.int32)
    wave_power: wp.array(dtype=wp.float64)
    drag_loss: wp.array(dtype=wp.float64)
    mooring_loss: wp.array(dtype=wp.float64)
    start_energy: wp.array(dtype=wp.float64)
    wave_force: wp.array(dtype=wp.float64)
    component_power: wp.array2d(dtype=wp.float64)
    v_col_histogram: wp.array2d(dtype=wp.int32)
    unresolved: wp.array(dtype=wp.int32)
    event_count: wp.array(dtype=wp.int32)
    event_time: wp.array2d(dtype=wp.float64)
    event_pair: wp.array2d(dtype=wp.int32)
    event_v_back: wp.array2d(dtype=wp.float64)
    event_v_front: wp.array2d(dtype=wp.float64)
    rafting_events: wp.array(dtype=wp.int32)
    raft_steps: wp.array(dtype=wp.int32)
    raft_stops: wp.array(dtype=wp.int32)
    overwash_samples: wp.array(dtype=wp.int32)


@wp.func
def accumulate_power(sea: ChainSea, forcing: FloeForcing, stats: PairStatistics, chain: int, f: int, t: wp.float64,
                     x: wp.float64, v: wp.float64, slope: wp.float64, water: wp.float64, dt: wp.float64,
                     displacement: wp.float64, booked: int):
    """The energy flows of floe f over the step starting at t, at (x [m], v [m/s], slope ∂η/∂x,
    water velocity V_w [m/s]). The sea loses the work of its forces on the floe, F = F_slope + F_drag
    + F_drift (F_slope = −m g ∂η/∂x of Eq. 5, the drift force of Eq. 15 or the pair forcing's), and
    what the drag dissipates in the water, F_drag (V_w − V) [J]; the mooring dashpot dissipates C V². The force is kept in
    wave_force, and the work of the last step (booked = 1) is the mean of its force and this one over
    the floe's actual ``displacement`` [m] in it, collisions and all (the velocity at a step's start
    would miss them, and a one-sided rule would add ½ m' a² dt² a step). With the
    components resolved, each component m's share of the sea's loss, F_slope,m V + F_drag V_w,m, is
    accumulated too (they sum to the total of the smooth part; the drag, quadratic in V_w − V, is
    shared out by each component's own water velocity)."""
    relative = water - v
    drag = forcing.water_density * forcing.c_d * forcing.wetted_area * wp.abs(relative) * relative
    drift = f64(0.0)
    if forcing.M_d != f64(0.0):
        drift = forcing.M_d * sigmoid_ramp(t, forcing.kappa, forcing.t_m)
    if forcing.pair_drift != f64(0.0):
        drift += forcing.pair_drift
    force = -forcing.mass * forcing.gravity * slope + drag + drift
    if booked != 0:
        # Trapezoidal: the mean of the last step's force and this one over the last step's displacement.
        stats.wave_power[f] = stats.wave_power[f] + f64(0.5) * (stats.wave_force[f] + force) * displacement
    stats.wave_force[f] = force
    if forcing.c_d != f64(0.0):
        stats.drag_loss[f] = stats.drag_loss[f] + drag * relative * dt
    if forcing.C != f64(0.0):
        stats.mooring_loss[f] = stats.mooring_loss[f] + forcing.C * v * v * dt
    if stats.component_power.shape[0] > f:
        scale = sea_scale(forcing, x, t)
        start = sea.component_offset[chain]
        for m in range(start, start + sea.component_count[chain]):
            amplitude = scale * component_amplitude(sea, chain, m, x)
            sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
            water_m = sea.omega[m] * amplitude * sin_theta * sea.coth_kh[m]
            if forcing.forcing_model != FORCING_SLOPE:
                excitation_sin = sea.excitation_sin[m]
                excitation_cos = sea.excitation_cos[m]
                if forcing.forcing_model == FORCING_PAIR:
                    # A regular sea's one component, with the floe's own excitation among its neighbours.
                    excitation_sin = forcing.excitation_sin
                    excitation_cos = forcing.excitation_cos
                # The component's excitation, less its share of the power radiated back.
                wave_m = amplitude * (excitation_sin * sin_theta + excitation_cos * cos_theta) \
                    - sea.radiation_share[m] * forcing.radiation_damping * (v - forcing.mean_velocity)
                stats.component_power[f, m - start] = stats.component_power[f, m - start] + (
                    wave_m * v + drag * water_m) * dt
            else:
                slope_m = amplitude * sea.wavenumber[m] * cos_theta
                stats.component_power[f, m - start] = stats.component_power[f, m - start] + (
                    -forcing.mass * forcing.gravity * slope_m * v + drag * water_m) * dt


@wp.func
def histogram_bin(v_col: wp.float64):
    """Bin of the V_col histogram: 64 log-spaced bins from 1e-4 to 1e2 m/s."""
    position = (wp.log10(wp.max(v_col, f64(1.0e-30))) - HISTOGRAM_LOG_LOW) / HISTOGRAM_LOG_SPAN * f64(HISTOGRAM_BINS)
    return wp.clamp(int(wp.floor(position)), 0, HISTOGRAM_BINS - 1)


@wp.func
def record_contact(layout: ChainLayout, stats: PairStatistics, chain: int, f: int, pair: int, step: int, t: wp.float64,
                   v_back: wp.float64, v_front: wp.float64, reduced_mass: wp.float64, restitution: wp.float64,
                   impulse: wp.float64, book_energy: int):
    """Book one impulse of pair f at time t [s] (velocities going in [m/s], the restitution used, the
    impulse [N s]): the kinetic energy it dissipates, ½ μ (1 − ε²) (v_back − v_front)² (Eq. 11), and
    the impulse, from average_start on; a contact event if the pair had no impulse in the previous
    step; and, for the pair's first impulse of the step at V_col = ½|v_back − v_front| (Eq. 13) of at
    least the resting speed, a collision (histogram, event log) and, from the impact speed up, an
    impact unless it falls within merge_radius of the first impact of the pair's current group.
    book_energy = 0 leaves the energy to the caller (the plastic cluster solve books it exactly)."""
    stamp = step + 1
    approach = v_back - v_front
    if t >= layout.average_start[chain]:
        if book_energy != 0:
            stats.dissipated[f] = stats.dissipated[f] + f64(0.5) * reduced_mass * (f64(1.0) - restitution * restitution) * approach * approach
        stats.contact_impulse[f] = stats.contact_impulse[f] + impulse
    previous = stats.pair_stamp[f]
    stats.pair_stamp[f] = stamp
    if previous == stamp:
        return
    if previous != step:
        stats.contact_events[f] = stats.contact_events[f] + 1
    v_col = f64(0.5) * wp.abs(approach)
    if v_col < layout.plastic_speed[chain]:
        return
    stats.collisions[f] = stats.collisions[f] + 1
    stats.v_col_sum[f] = stats.v_col_sum[f] + v_col
    wp.atomic_add(stats.v_col_histogram, chain, histogram_bin(v_col), 1)
    slot = wp.atomic_add(stats.event_count, chain, 1)
    if slot < stats.event_time.shape[1]:
        stats.event_time[chain, slot] = t
        stats.event_pair[chain, slot] = pair
        stats.event_v_back[chain, slot] = v_back
        stats.event_v_front[chain, slot] = v_front
    if v_col >= layout.impact_speed[chain] and t - stats.impact_group[f] > layout.merge_radius[chain]:
        stats.impacts[f] = stats.impacts[f] + 1
        stats.impact_group[f] = t
