"""Long 1D chains of floes: neighbours collide through per-pair kernels.

Each floe obeys Eq. 5 at its own position (slope sliding, drag, optional mooring) plus the
sigmoid drift force of Eq. 15, under a sea that is a sum of components (one for a regular
wave, many for a JONSWAP sea), optionally attenuated along x. A step is:

1. ``advance_regular_floes`` / ``advance_spectral_floes``: fixed-step RK4 of every floe's free
   motion (no contact), one kernel per kind of sea. The state is double-buffered, shape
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

from .contact import collision_velocities, half_chord
from .rafting import CONTACT_COLLISION, RAFT_BACK_ON_TOP, contact_kind, edge_water, floe_corners, raft_normal_force
from .sliding import sigmoid_ramp, sliding_force
from .waves import C2, C4, C6, C8, C10, C12, C14, S3, S5, S7, S9, S11, S13, sin_cos, wave_envelope

f64 = wp.float64

wp.set_module_options({"enable_backward": False})

BOUNDARY_OPEN = wp.constant(0)
BOUNDARY_PERIODIC = wp.constant(1)
BOUNDARY_MOORED = wp.constant(2)
CONTACT_HARD = wp.constant(0)
CONTACT_SOFT = wp.constant(1)
HISTOGRAM_BINS = wp.constant(64)
# Floes per contact region: one mark covers the pairs whose back floes are in the run.
REGION_FLOES = wp.constant(8)
# Restitution sweeps over a cluster before its exact plastic solve; position sweeps that remove its
# overlaps.
CLUSTER_RESTITUTION_SWEEPS = wp.constant(2)
# Relative speed [m/s] below which a pair is not approaching in the final check of a cluster.
APPROACH_TOLERANCE = wp.constant(f64(1.0e-12))
CLUSTER_POSITION_SWEEPS = wp.constant(4)
# Sub-steps of the soft contact: SOFT_STEPS_PER_RADIAN per radian of the contact's own oscillation
# (ω = sqrt(k/μ)), so that the symplectic sub-steps resolve it (ω h = 0.2), at most SOFT_MAX_SUBSTEPS.
SOFT_STEPS_PER_RADIAN = wp.constant(f64(20.0))
SOFT_MAX_SUBSTEPS = wp.constant(4096)
# V_col histogram: log-spaced bins from 1e-4 to 1e2 m/s.
HISTOGRAM_LOG_LOW = wp.constant(f64(-4.0))
HISTOGRAM_LOG_SPAN = wp.constant(f64(6.0))
QUARTER_PI = wp.constant(f64(0.7853981633974483))


@wp.struct
class ChainSea:
    """Per-chain sea and physics (shape (chain_count,)) and sea components (shape (component_count,)).

    component_offset/component_count: the chain's run of components; amplitude a_m [m],
    wavenumber k_m [1/m], omega ω_m [rad/s], phase φ_m [rad], coth_kh coth(k_m h).
    t_s [s], beta: transient envelope on every component; attenuation [1/m]: amplitudes decay as
    exp(−attenuation (x − origin)); origin [m]; c_m, c_d; water_density [kg/m³]; gravity [m/s²];
    M_d [N] drift force per floe, kappa [1/s], t_m [s] (Eq. 15).
    Amplitude profiles (coupled attenuation): a chain with profile_nodes > 1 takes component m's
    amplitude at x from profile[m, :], sampled at profile_start + i profile_step [m] (linear in
    between, held beyond the ends) instead of amplitude[m] and the exponential attenuation.
    The potential forcing (forcing_model FORCING_POTENTIAL, per chain): radiation_damping B₁₁ [N s/m]
    per chain; per component, excitation_sin and excitation_cos [N/m], the coefficients of a_m sin θ_m
    and a_m cos θ_m in the floe's excitation, and radiation_share, the component's part of the
    radiated power B₁₁ (V − V̄) V in the per-component energy books (zero under the slope forcing);
    radiation_memory τ [s] per chain, over which a floe's running mean velocity V̄ is taken (the
    damping acts on V − V̄: a drifting body does not radiate).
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
    c_d: wp.array(dtype=wp.float64)
    water_density: wp.array(dtype=wp.float64)
    gravity: wp.array(dtype=wp.float64)
    M_d: wp.array(dtype=wp.float64)
    kappa: wp.array(dtype=wp.float64)
    t_m: wp.array(dtype=wp.float64)
    profile_nodes: wp.array(dtype=wp.int32)
    profile_start: wp.array(dtype=wp.float64)
    profile_step: wp.array(dtype=wp.float64)
    profile: wp.array2d(dtype=wp.float64)
    forcing_model: wp.array(dtype=wp.int32)
    radiation_damping: wp.array(dtype=wp.float64)
    excitation_sin: wp.array(dtype=wp.float64)
    excitation_cos: wp.array(dtype=wp.float64)
    radiation_share: wp.array(dtype=wp.float64)
    radiation_memory: wp.array(dtype=wp.float64)


# The forcing models of a chain (floewarp.chains.FORCING_MODELS).
FORCING_SLOPE = wp.constant(0)
FORCING_POTENTIAL = wp.constant(1)


@wp.struct
class ChainLayout:
    """Chains as runs of floes: floe_offset, floe_count, boundary (BOUNDARY_*), length [m] of a
    periodic domain, contact (CONTACT_*), restitution ε, contact_stiffness [N/m] and contact_damping
    [N s/m] of the soft contact, mooring K [N/m] and C [N s/m] of the two end floes of a moored chain;
    plastic_speed [m/s] (V_col below which a hard contact is plastic), impact_speed [m/s] (V_col from
    which a collision is an impact), merge_radius [s] (impacts of one pair closer than this are one),
    average_start [s] (start of the window of the energy accumulators), held (1: floes held in place,
    for the drag-only attenuation check), c_m (added mass): the floes' inertia is m (1 + c_m) (Eq. 5),
    which sets their kinetic energy, what a contact dissipates, and how a spring accelerates them (a
    restitution impulse's velocities do not depend on it: c_m is the same for both floes); all shape
    (chain_count,). floe_chain: chain of each floe, shape (floe_count,). Rafting and overwash
    (``kernels.rafting``), shape (chain_count,): edge_barrier (1: the floes carry barriers, no
    rafting), barrier_height [m], raft_friction μ, thickness T [m], overwash_stride (steps between
    two overwash samples)."""

    floe_offset: wp.array(dtype=wp.int32)
    floe_count: wp.array(dtype=wp.int32)
    boundary: wp.array(dtype=wp.int32)
    length: wp.array(dtype=wp.float64)
    contact: wp.array(dtype=wp.int32)
    restitution: wp.array(dtype=wp.float64)
    contact_stiffness: wp.array(dtype=wp.float64)
    contact_damping: wp.array(dtype=wp.float64)
    K: wp.array(dtype=wp.float64)
    C: wp.array(dtype=wp.float64)
    plastic_speed: wp.array(dtype=wp.float64)
    impact_speed: wp.array(dtype=wp.float64)
    merge_radius: wp.array(dtype=wp.float64)
    average_start: wp.array(dtype=wp.float64)
    held: wp.array(dtype=wp.int32)
    c_m: wp.array(dtype=wp.float64)
    floe_chain: wp.array(dtype=wp.int32)
    edge_barrier: wp.array(dtype=wp.int32)
    barrier_height: wp.array(dtype=wp.float64)
    raft_friction: wp.array(dtype=wp.float64)
    thickness: wp.array(dtype=wp.float64)
    overwash_stride: wp.array(dtype=wp.int32)


@wp.struct
class Floes:
    """Per-floe properties, shape (floe_count,): diameter D [m], mass [kg], rest_position [m] (read
    by moored floes only). Double-buffered state, shape (2, floe_count), row step % 2 at the start of
    a step: position, velocity, and the pitched half extent (Eqs. 9–10) [m]. touched: step + 1 once a
    contact has changed the floe in that step. active_region: step + 1 while the region's pairs need
    contact passes, shape (ceil(floe_count / REGION_FLOES),). contact_stamp: step + 1 when one of the
    floe's pairs overlapped after the free flight. cluster_start / cluster_end: step + 1 on the first
    floe of an unresolved cluster, and its last pair's back floe; cluster_region: step + 1 on the
    region of a cluster's first floe. block_mass [kg], block_momentum [kg m/s], block_previous and
    velocity_before [m/s]: scratch of the plastic cluster solve, written only by a cluster's thread.
    free_force [N]: m (1 + c_m) times the floe's mean acceleration over the free flight of the step,
    every force but the contacts (written with the energy flows). mean_velocity [m/s]: the floe's
    running mean velocity over the chain's radiation_memory (potential forcing only). raft_state:
    state of the pair whose back floe is f, CONTACT_COLLISION (0) or which floe rides on top
    (``kernels.rafting``)."""

    diameter: wp.array(dtype=wp.float64)
    mass: wp.array(dtype=wp.float64)
    rest_position: wp.array(dtype=wp.float64)
    position: wp.array2d(dtype=wp.float64)
    velocity: wp.array2d(dtype=wp.float64)
    half_extent: wp.array2d(dtype=wp.float64)
    touched: wp.array(dtype=wp.int32)
    active_region: wp.array(dtype=wp.int32)
    contact_stamp: wp.array(dtype=wp.int32)
    cluster_start: wp.array(dtype=wp.int32)
    cluster_end: wp.array(dtype=wp.int32)
    cluster_region: wp.array(dtype=wp.int32)
    block_mass: wp.array(dtype=wp.float64)
    block_momentum: wp.array(dtype=wp.float64)
    block_previous: wp.array(dtype=wp.int32)
    velocity_before: wp.array(dtype=wp.float64)
    free_force: wp.array(dtype=wp.float64)
    mean_velocity: wp.array(dtype=wp.float64)
    raft_state: wp.array(dtype=wp.int32)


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


@wp.struct
class FloeForcing:
    """Constants of one floe's Eq. 5 (+ Eq. 15 drift) for a step, read once from the arrays: mass
    [kg], wetted area W [m²], 1/(m(1+c_m)) [1/kg], mooring K [N/m], C [N s/m] and rest position [m]
    (zero K and C for a free floe); the chain's gravity [m/s²], water density [kg/m³], c_d, drift
    M_d [N], κ [1/s], t_m [s]; its envelope t_s [s], β and attenuation [1/m] from origin [m]; its
    forcing model (FORCING_SLOPE or FORCING_POTENTIAL), radiation damping B₁₁ [N s/m] and the
    excitation coefficients [N/m] of its sea's first component (a regular sea's only one), its
    running mean velocity V̄ [m/s] at mean_time [s] (the step's start, set by the RK4 kernel) and
    the memory τ [s] of that mean."""

    mass: wp.float64
    wetted_area: wp.float64
    inverse_inertia: wp.float64
    K: wp.float64
    C: wp.float64
    rest_position: wp.float64
    gravity: wp.float64
    water_density: wp.float64
    c_d: wp.float64
    M_d: wp.float64
    kappa: wp.float64
    t_m: wp.float64
    t_s: wp.float64
    beta: wp.float64
    attenuation: wp.float64
    origin: wp.float64
    forcing_model: int
    radiation_damping: wp.float64
    excitation_sin: wp.float64
    excitation_cos: wp.float64
    mean_velocity: wp.float64
    mean_time: wp.float64
    radiation_memory: wp.float64


@wp.func
def floe_forcing(layout: ChainLayout, floes: Floes, sea: ChainSea, chain: int, f: int):
    """The FloeForcing of floe f of ``chain``: only the two end floes of a moored chain are moored."""
    forcing = FloeForcing()
    diameter = floes.diameter[f]
    forcing.mass = floes.mass[f]
    forcing.wetted_area = QUARTER_PI * diameter * diameter
    forcing.inverse_inertia = f64(1.0) / (forcing.mass * (f64(1.0) + sea.c_m[chain]))
    forcing.K = f64(0.0)
    forcing.C = f64(0.0)
    forcing.rest_position = f64(0.0)
    if layout.boundary[chain] == BOUNDARY_MOORED:
        i = f - layout.floe_offset[chain]
        if i == 0 or i == layout.floe_count[chain] - 1:
            forcing.K = layout.K[chain]
            forcing.C = layout.C[chain]
            forcing.rest_position = floes.rest_position[f]
    forcing.gravity = sea.gravity[chain]
    forcing.water_density = sea.water_density[chain]
    forcing.c_d = sea.c_d[chain]
    forcing.M_d = sea.M_d[chain]
    forcing.kappa = sea.kappa[chain]
    forcing.t_m = sea.t_m[chain]
    forcing.t_s = sea.t_s[chain]
    forcing.beta = sea.beta[chain]
    forcing.attenuation = sea.attenuation[chain]
    forcing.origin = sea.origin[chain]
    forcing.forcing_model = sea.forcing_model[chain]
    forcing.radiation_damping = sea.radiation_damping[chain]
    # A regular sea's one component: its excitation coefficients ride with the floe's constants.
    first = sea.component_offset[chain]
    forcing.excitation_sin = sea.excitation_sin[first]
    forcing.excitation_cos = sea.excitation_cos[first]
    forcing.mean_velocity = floes.mean_velocity[f]
    forcing.mean_time = f64(0.0)
    forcing.radiation_memory = sea.radiation_memory[chain]
    return forcing


@wp.func
def envelope_decay(t_s: wp.float64, beta: wp.float64, attenuation: wp.float64, origin: wp.float64, x: wp.float64,
                   t: wp.float64):
    """Transient envelope (t_s [s], β) × exponential attenuation [1/m] from origin [m], at x, t [-]."""
    scale = wave_envelope(t, f64(1.0), t_s, beta)
    if attenuation > f64(0.0):
        scale = scale * wp.exp(-attenuation * (x - origin))
    return scale


@wp.func
def sea_scale(forcing: FloeForcing, x: wp.float64, t: wp.float64):
    """Factor [-] on every component's amplitude at x, t: transient envelope × attenuation."""
    return envelope_decay(forcing.t_s, forcing.beta, forcing.attenuation, forcing.origin, x, t)


@wp.func
def component_amplitude(sea: ChainSea, chain: int, m: int, x: wp.float64):
    """Amplitude [m] of sea component m at x: its profile there (coupled attenuation) or a_m."""
    nodes = sea.profile_nodes[chain]
    if nodes < 2:
        return sea.amplitude[m]
    position = wp.clamp((x - sea.profile_start[chain]) / sea.profile_step[chain], f64(0.0), f64(nodes - 1))
    i = wp.min(int(wp.floor(position)), nodes - 2)
    w = position - f64(i)
    return sea.profile[m, i] * (f64(1.0) - w) + sea.profile[m, i + 1] * w


@wp.func
def sea_at(sea: ChainSea, forcing: FloeForcing, chain: int, x: wp.float64, t: wp.float64):
    """(surface slope ∂η/∂x [-], surface particle velocity V_w [m/s]) of the chain's sea at x, t:
    the sum over its components of Eqs. 6–7b, with envelope and attenuation."""
    scale = sea_scale(forcing, x, t)
    slope = f64(0.0)
    water_velocity = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * component_amplitude(sea, chain, m, x)
        sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
        slope += amplitude * sea.wavenumber[m] * cos_theta
        water_velocity += sea.omega[m] * amplitude * sin_theta * sea.coth_kh[m]
    return slope, water_velocity


@wp.func
def acceleration_in_sea(forcing: FloeForcing, t: wp.float64, x: wp.float64, v: wp.float64,
                        slope: wp.float64, water_velocity: wp.float64):
    """Ẍ [m/s²] of a floe at x [m], v [m/s]: Eq. 5 from the sea's slope and surface velocity there,
    plus the drift force M_d σ(t) of Eq. 15."""
    force = sliding_force(forcing.mass, forcing.gravity, slope, forcing.water_density, forcing.c_d,
                          forcing.wetted_area, water_velocity, v, x - forcing.rest_position,
                          forcing.K, forcing.C)
    if forcing.M_d != f64(0.0):
        force += forcing.M_d * sigmoid_ramp(t, forcing.kappa, forcing.t_m)
    return force * forcing.inverse_inertia


@wp.func
def floe_acceleration(sea: ChainSea, forcing: FloeForcing, chain: int, t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] of a floe under the chain's whole sea (every component) at x, t."""
    slope, water_velocity = sea_at(sea, forcing, chain, x, t)
    return acceleration_in_sea(forcing, t, x, v, slope, water_velocity)


@wp.func
def sincos_small(delta: wp.float64):
    """(sin δ, cos δ) for |δ| ≲ 0.4 by Taylor series to δ¹⁴ (truncation below 1e-17 there); below
    |δ| = 5e-4 (the usual in-step phase corrections) three terms reach the same accuracy."""
    d2 = delta * delta
    if wp.abs(delta) < f64(5.0e-4):
        return delta + delta * d2 * S3, f64(1.0) + d2 * (C2 + d2 * C4)
    s = delta + delta * d2 * (S3 + d2 * (S5 + d2 * (S7 + d2 * (S9 + d2 * (S11 + d2 * S13)))))
    c = f64(1.0) + d2 * (C2 + d2 * (C4 + d2 * (C6 + d2 * (C8 + d2 * (C10 + d2 * (C12 + d2 * C14))))))
    return s, c


@wp.func
def add_angle(sin_phase: wp.float64, cos_phase: wp.float64, sin_delta: wp.float64, cos_delta: wp.float64):
    """(sin, cos) of a phase advanced by an angle δ whose sin and cos are given (angle addition)."""
    return sin_phase * cos_delta + cos_phase * sin_delta, cos_phase * cos_delta - sin_phase * sin_delta


@wp.func
def rotate(sin_phase: wp.float64, cos_phase: wp.float64, delta: wp.float64):
    """(sin, cos) of the phase advanced by a small δ [rad]."""
    s, c = sincos_small(delta)
    return add_angle(sin_phase, cos_phase, s, c)


@wp.func
def running_mean_velocity(forcing: FloeForcing, t: wp.float64, v: wp.float64):
    """V̄ [m/s] at t inside a step: the mean at the step's start, moved by (t − t₀)(V − V̄)/τ."""
    lag = (t - forcing.mean_time) / forcing.radiation_memory
    return forcing.mean_velocity + lag * (v - forcing.mean_velocity)


@wp.func
def potential_acceleration(forcing: FloeForcing, t: wp.float64, x: wp.float64, v: wp.float64,
                           excitation: wp.float64, water_velocity: wp.float64):
    """Ẍ [m/s²] of a floe under the potential forcing: (m + A₁₁) Ẍ = excitation − B₁₁ (V − V̄) + drag
    + mooring + drift (Eq. 15), with A₁₁ in inverse_inertia and V̄ the floe's running mean velocity,
    which follows dV̄/dt = (V − V̄)/τ from the step's start."""
    force = sliding_force(forcing.mass, forcing.gravity, f64(0.0), forcing.water_density, forcing.c_d,
                          forcing.wetted_area, water_velocity, v, x - forcing.rest_position, forcing.K, forcing.C)
    force += excitation - forcing.radiation_damping * (v - running_mean_velocity(forcing, t, v))
    if forcing.M_d != f64(0.0):
        force += forcing.M_d * sigmoid_ramp(t, forcing.kappa, forcing.t_m)
    return force * forcing.inverse_inertia


@wp.func
def regular_acceleration(forcing: FloeForcing, amplitude: wp.float64, wavenumber: wp.float64, omega: wp.float64,
                         coth_kh: wp.float64, t: wp.float64, x: wp.float64, v: wp.float64, sin_phase: wp.float64,
                         cos_phase: wp.float64):
    """Ẍ [m/s²] of a floe under one regular component (a_m [m], k [1/m], ω [rad/s], coth kh) whose
    phase sin/cos at (x, t) are given: ``floe_acceleration`` without the trigonometry."""
    scaled = sea_scale(forcing, x, t) * amplitude
    if forcing.forcing_model == FORCING_POTENTIAL:
        return potential_acceleration(forcing, t, x, v,
                                      scaled * (forcing.excitation_sin * sin_phase + forcing.excitation_cos * cos_phase),
                                      omega * scaled * sin_phase * coth_kh)
    return acceleration_in_sea(forcing, t, x, v, scaled * wavenumber * cos_phase, omega * scaled * sin_phase * coth_kh)


@wp.func
def potential_sea_at(sea: ChainSea, forcing: FloeForcing, chain: int, x: wp.float64, t: wp.float64):
    """(excitation [N], surface slope ∂η/∂x [-], water velocity V_w [m/s]) of the chain's sea at x, t
    under the potential forcing: Σ_m a_m (F_s,m sin θ_m + F_c,m cos θ_m) with each component's own
    coefficients, and the slope and V_w of Eqs. 6–7b (the pitched edges and the drag), envelope and
    attenuation included."""
    scale = sea_scale(forcing, x, t)
    excitation = f64(0.0)
    slope = f64(0.0)
    water_velocity = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * component_amplitude(sea, chain, m, x)
        sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
        excitation += amplitude * (sea.excitation_sin[m] * sin_theta + sea.excitation_cos[m] * cos_theta)
        slope += amplitude * sea.wavenumber[m] * cos_theta
        water_velocity += sea.omega[m] * amplitude * sin_theta * sea.coth_kh[m]
    return excitation, slope, water_velocity


@wp.func
def potential_stage(sea: ChainSea, forcing: FloeForcing, chain: int, t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] of a floe under the potential forcing at one RK4 stage (t, x, v): a direct sum."""
    excitation, _slope, water_velocity = potential_sea_at(sea, forcing, chain, x, t)
    return potential_acceleration(forcing, t, x, v, excitation, water_velocity)


@wp.func
def free_flight_potential(sea: ChainSea, forcing: FloeForcing, floes: Floes, chain: int, f: int, t: wp.float64,
                          x: wp.float64, v: wp.float64, dt: wp.float64):
    """``free_flight_regular`` under the potential forcing (the same five values, any number of
    components): four direct sums over the components, one per RK4 stage, not the slope forcing's
    in-step rotations and moments. The stage-1 "slope" it returns is the slope whose Eq. 5 force
    −m g ∂η/∂x equals the potential wave force, excitation − B₁₁ (V − V̄), which the energy books
    then charge to the sea (the radiated power B₁₁ (V − V̄) V goes back to it)."""
    half = f64(0.5) * dt
    sixth = dt / f64(6.0)
    excitation, _slope, water = potential_sea_at(sea, forcing, chain, x, t)
    a1 = potential_acceleration(forcing, t, x, v, excitation, water)
    v2 = v + half * a1
    a2 = potential_stage(sea, forcing, chain, t + half, x + half * v, v2)
    v3 = v + half * a2
    a3 = potential_stage(sea, forcing, chain, t + half, x + half * v2, v3)
    v4 = v + dt * a3
    a4 = potential_stage(sea, forcing, chain, t + dt, x + dt * v3, v4)
    x_new = x + sixth * (v + f64(2.0) * (v2 + v3) + v4)
    v_new = v + sixth * (a1 + f64(2.0) * (a2 + a3) + a4)
    end_slope, _end_water = sea_at(sea, forcing, chain, x_new, t + dt)  # the pitched edges need no excitation
    equivalent_slope = -(excitation - forcing.radiation_damping * (v - forcing.mean_velocity)) / (
        forcing.mass * forcing.gravity)
    return x_new, v_new, half_chord(floes.diameter[f], end_slope), equivalent_slope, water


# Largest in-step phase shift k_m E [rad] for which the moment series (through E³) of SeaMoments
# is used: its first neglected term is (k E)⁴ / 24 < 5e-18 of the sum's scale.
MOMENT_SHIFT_LIMIT = wp.constant(f64(1.0e-4))


@wp.struct
class SeaMoments:
    """One pass over a many-component sea for one floe and step (before envelope × attenuation).

    slope_start, water_start: Σ a_m k_m cos θ_m and Σ w_m sin θ_m at the start, θ_m = k_m x − ω_m t + φ_m,
    w_m = ω_m a_m coth(k_m h) (Eqs. 6–7b). mid_* about θ_m + δ_m, δ_m = ½dt (k_m v − ω_m) (the
    phase of RK4 stage 2), end_* about θ_m + 2δ_m (stage 4 and the step's end, less their shift):
    slope moments [Σ a k cos, Σ a k² sin, Σ a k³ cos, Σ a k⁴ sin], water moments [Σ w sin,
    Σ w k cos, Σ w k² sin, Σ w k³ cos]. largest_wavenumber [1/m] bounds the series' error."""

    slope_start: wp.float64
    water_start: wp.float64
    mid_slope: wp.vec4d
    mid_water: wp.vec4d
    end_slope: wp.vec4d
    end_water: wp.vec4d
    largest_wavenumber: wp.float64


@wp.func
def add_moments(slope: wp.vec4d, water: wp.vec4d, amplitude: wp.float64, wavenumber: wp.float64, weight: wp.float64,
                sin_phase: wp.float64, cos_phase: wp.float64):
    """Add one component (a_m, k_m, w_m) at a phase to the slope and water-velocity moments."""
    k2 = wavenumber * wavenumber
    ak = amplitude * wavenumber
    wk = weight * wavenumber
    slope = slope + wp.vec4d(ak * cos_phase, ak * wavenumber * sin_phase, ak * k2 * cos_phase, ak * k2 * wavenumber * sin_phase)
    water = water + wp.vec4d(weight * sin_phase, wk * cos_phase, wk * wavenumber * sin_phase, wk * k2 * cos_phase)
    return slope, water


@wp.func
def sea_moments(sea: ChainSea, chain: int, x: wp.float64, v: wp.float64, t: wp.float64, half: wp.float64):
    """The SeaMoments of the chain's sea for a floe at x [m] with velocity v [m/s] at t [s], step 2 half."""
    moments = SeaMoments()
    moments.slope_start = f64(0.0)
    moments.water_start = f64(0.0)
    moments.largest_wavenumber = f64(0.0)
    mid_slope = wp.vec4d()
    mid_water = wp.vec4d()
    end_slope = wp.vec4d()
    end_water = wp.vec4d()
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        k = sea.wavenumber[m]
        # Profiles vary over many floe diameters: their value at the step's start serves every stage.
        amplitude = component_amplitude(sea, chain, m, x)
        weight = sea.omega[m] * amplitude * sea.coth_kh[m]
        s0, c0 = sin_cos(k * x - sea.omega[m] * t + sea.phase[m])
        moments.slope_start += amplitude * k * c0
        moments.water_start += weight * s0
        sin_delta, cos_delta = sincos_small(half * (k * v - sea.omega[m]))
        s2, c2 = add_angle(s0, c0, sin_delta, cos_delta)
        mid_slope, mid_water = add_moments(mid_slope, mid_water, amplitude, k, weight, s2, c2)
        s22, c22 = add_angle(s2, c2, sin_delta, cos_delta)
        end_slope, end_water = add_moments(end_slope, end_water, amplitude, k, weight, s22, c22)
        moments.largest_wavenumber = wp.max(moments.largest_wavenumber, k)
    moments.mid_slope = mid_slope
    moments.mid_water = mid_water
    moments.end_slope = end_slope
    moments.end_water = end_water
    return moments


@wp.func
def shifted_slope(moments: wp.vec4d, shift: wp.float64):
    """Σ a_m k_m cos(b_m + k_m E) from slope moments about b_m, for the shift E [m] (through E³)."""
    return moments[0] - shift * (moments[1] + shift * (f64(0.5) * moments[2] - shift * moments[3] / f64(6.0)))


@wp.func
def shifted_water(moments: wp.vec4d, shift: wp.float64):
    """Σ w_m sin(b_m + k_m E) from water-velocity moments about b_m, for the shift E [m] (through E³)."""
    return moments[0] + shift * (moments[1] - shift * (f64(0.5) * moments[2] + shift * moments[3] / f64(6.0)))


@wp.func
def shifted_acceleration(sea: ChainSea, forcing: FloeForcing, chain: int, largest_wavenumber: wp.float64,
                         slope_moments: wp.vec4d, water_moments: wp.vec4d, shift: wp.float64,
                         t: wp.float64, x: wp.float64, v: wp.float64):
    """Ẍ [m/s²] at an RK4 stage (t, x, v) whose phases are the moments' base phases shifted by k_m E,
    E = ``shift`` [m]: from the moments while the series holds, else by the direct sum."""
    if largest_wavenumber * wp.abs(shift) < MOMENT_SHIFT_LIMIT:
        scale = sea_scale(forcing, x, t)
        return acceleration_in_sea(forcing, t, x, v, scale * shifted_slope(slope_moments, shift),
                                   scale * shifted_water(water_moments, shift))
    return floe_acceleration(sea, forcing, chain, t, x, v)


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
    if forcing.forcing_model == FORCING_POTENTIAL:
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


@wp.func
def accumulate_power(sea: ChainSea, forcing: FloeForcing, stats: PairStatistics, chain: int, f: int, t: wp.float64,
                     x: wp.float64, v: wp.float64, slope: wp.float64, water: wp.float64, dt: wp.float64,
                     displacement: wp.float64, booked: int):
    """The energy flows of floe f over the step starting at t, at (x [m], v [m/s], slope ∂η/∂x,
    water velocity V_w [m/s]). The sea loses the work of its forces on the floe, F = F_slope + F_drag
    + F_drift (F_slope = −m g ∂η/∂x of Eq. 5, the drift force of Eq. 15), and what the drag dissipates
    in the water, F_drag (V_w − V) [J]; the mooring dashpot dissipates C V². The force is kept in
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
            if forcing.forcing_model == FORCING_POTENTIAL:
                # The component's excitation, less its share of the power radiated back.
                wave_m = amplitude * (sea.excitation_sin[m] * sin_theta + sea.excitation_cos[m] * cos_theta) \
                    - sea.radiation_share[m] * forcing.radiation_damping * (v - forcing.mean_velocity)
                stats.component_power[f, m - start] = stats.component_power[f, m - start] + (
                    wave_m * v + drag * water_m) * dt
            else:
                slope_m = amplitude * sea.wavenumber[m] * cos_theta
                stats.component_power[f, m - start] = stats.component_power[f, m - start] + (
                    -forcing.mass * forcing.gravity * slope_m * v + drag * water_m) * dt


def _advance_floes_kernel(many_components: bool):
    """The RK4 kernel for the floes of one kind of sea (one component, or many): two kernels, so
    that the one-component kernel keeps the few registers it needs on a GPU."""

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
            if floes.contact_stamp[f] == step:
                stats.floe_contact_steps[f] = stats.floe_contact_steps[f] + 1
            x = floes.position[start, f]
            v = floes.velocity[start, f]
            forcing = floe_forcing(layout, floes, sea, chain, f)
            forcing.mean_time = t
            x_new = f64(0.0)
            v_new = f64(0.0)
            half_extent = f64(0.0)
            slope = f64(0.0)
            water = f64(0.0)
            if wp.static(many_components):
                if forcing.forcing_model == FORCING_POTENTIAL:
                    x_new, v_new, half_extent, slope, water = free_flight_potential(sea, forcing, floes, chain, f, t,
                                                                                    x, v, dt)
                else:
                    x_new, v_new, half_extent, slope, water = free_flight_spectral(sea, forcing, floes, chain, f, t,
                                                                                   x, v, dt)
            else:
                x_new, v_new, half_extent, slope, water = free_flight_regular(sea, forcing, floes, chain, f, t, x, v, dt)
            if layout.held[chain] != 0:
                x_new = x
                v_new = f64(0.0)
            if forcing.forcing_model == FORCING_POTENTIAL:
                # The running mean the radiation damping is measured from, fed the step's mean velocity.
                weight = f64(1.0) - wp.exp(-dt / forcing.radiation_memory)
                floes.mean_velocity[f] = forcing.mean_velocity + weight * ((x_new - x) / dt - forcing.mean_velocity)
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

    return wp.kernel(advance_floes, name="advance_spectral_floes" if many_components else "advance_regular_floes")


advance_regular_floes = _advance_floes_kernel(False)
advance_spectral_floes = _advance_floes_kernel(True)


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
def previous_floe(layout: ChainLayout, f: int):
    """The up-wave neighbour of floe f (the back floe of the pair whose front is f), or −1."""
    chain = layout.floe_chain[f]
    first = layout.floe_offset[chain]
    if f > first:
        return f - 1
    if layout.boundary[chain] == BOUNDARY_PERIODIC and layout.floe_count[chain] >= 2:
        return first + layout.floe_count[chain] - 1
    return -1


@wp.func
def mark_region(floes: Floes, f: int, stamp: int):
    """Mark the region of the pair whose back floe is f for this step's contact passes."""
    if f >= 0:
        floes.active_region[f // REGION_FLOES] = stamp


@wp.func
def pair_gap(floes: Floes, row: int, f: int, j: int, wrap: wp.float64):
    """Gap [m] between the pitched edges of back floe f and front floe j (wrap added to j) in state row."""
    return (floes.position[row, j] + wrap - floes.half_extent[row, j]) - (floes.position[row, f] + floes.half_extent[row, f])


@wp.func
def histogram_bin(v_col: wp.float64):
    """Bin of the V_col histogram: 64 log-spaced bins from 1e-4 to 1e2 m/s."""
    position = (wp.log10(wp.max(v_col, f64(1.0e-30))) - HISTOGRAM_LOG_LOW) / HISTOGRAM_LOG_SPAN * f64(HISTOGRAM_BINS)
    return wp.clamp(int(wp.floor(position)), 0, HISTOGRAM_BINS - 1)


@wp.func
def inertia(layout: ChainLayout, floes: Floes, chain: int, f: int):
    """Inertia m (1 + c_m) [kg] of floe f (Eq. 5)."""
    return floes.mass[f] * (f64(1.0) + layout.c_m[chain])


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
def surface_at(sea: ChainSea, chain: int, x: wp.float64, t: wp.float64):
    """(elevation η [m], slope ∂η/∂x [-]) of the chain's sea at x, t: the sum over its components of
    Eq. 6, with envelope and attenuation (the pose of a floe that follows the surface)."""
    scale = envelope_decay(sea.t_s[chain], sea.beta[chain], sea.attenuation[chain], sea.origin[chain], x, t)
    elevation = f64(0.0)
    slope = f64(0.0)
    start = sea.component_offset[chain]
    for m in range(start, start + sea.component_count[chain]):
        amplitude = scale * component_amplitude(sea, chain, m, x)
        sin_theta, cos_theta = sin_cos(sea.wavenumber[m] * x - sea.omega[m] * t + sea.phase[m])
        elevation += amplitude * sin_theta
        slope += amplitude * sea.wavenumber[m] * cos_theta
    return elevation, slope


@wp.func
def floe_draft(sea: ChainSea, floes: Floes, chain: int, f: int):
    """Draft d = m / (ρ π R²) [m] of floe f."""
    return floes.mass[f] / (sea.water_density[chain] * QUARTER_PI * floes.diameter[f] * floes.diameter[f])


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
