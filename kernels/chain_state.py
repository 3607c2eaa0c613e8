"""A floe chain's parameters and state (``kernels.chain``): the sea of each chain (``ChainSea``), the
chains as runs of floes (``ChainLayout``), the floes' double-buffered state (``Floes``), one floe's
constants for a step (``FloeForcing``, ``floe_forcing``), and the pair bookkeeping every phase
shares: a floe's neighbours (``pair_of``, ``previous_floe``), the pair's gap and inertia, and the
contact regions' marks."""

import warp as wp

from .build_options import MODULE_OPTIONS


f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)


BOUNDARY_OPEN = wp.constant(0)
BOUNDARY_PERIODIC = wp.constant(1)
BOUNDARY_MOORED = wp.constant(2)
CONTACT_HARD = wp.constant(0)
CONTACT_SOFT = wp.constant(1)
# Floes per contact region: one mark covers the pairs whose back floes are in the run.
REGION_FLOES = wp.constant(8)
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
    The pair forcing (FORCING_PAIR; ``kernels.chain_pair``): the potential forcing's constants, and
    per chain pair_nodes (the gap nodes of its components' rows of pair_table, 0 otherwise); per
    component, pair_table (component_count, nodes × (1 + PAIR_INTERACTION_SLOTS)): the nodes'
    log(s/D), then per node the interaction a floe takes from a neighbour at that gap at the
    component's kD (``chain_sea.component_interaction``), and drift_coefficient [N/m²], a lone
    floe's mean drift per a² at the component's kD.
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
    pair_nodes: wp.array(dtype=wp.int32)
    pair_table: wp.array2d(dtype=wp.float64)
    drift_coefficient: wp.array(dtype=wp.float64)


@wp.struct
class NeighbourBrackets:
    """A floe's two pairs under the pair forcing, for one step (``kernels.chain_pair``): for the
    pair up-wave of it (the floe its front disk) and the pair down-wave (the floe its back disk),
    whether there is one (up, down: 1 or 0), the lower gap node of the bracket of that pair's
    running-mean gap and the weight of the node above it [-] (linear in log s/D). The same for every
    sea component: each component's row of the pair table has the chain's gap nodes. All zero (no
    neighbour): the potential forcing's, which the pair's interaction leaves as it is."""

    up: int
    up_lower: int
    up_weight: wp.float64
    down: int
    down_lower: int
    down_weight: wp.float64


# The forcing models of a chain (floewarp.chains.FORCING_MODELS).
FORCING_SLOPE = wp.constant(0)
FORCING_POTENTIAL = wp.constant(1)
FORCING_PAIR = wp.constant(2)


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
    running mean velocity over the chain's radiation_memory (potential and pair forcings). mean_gap
    [m], shape (2, floe_count), double-buffered as the state: the running mean over the same memory
    of the centre gap (distance less the two radii) of the pair whose back floe is f (pair forcing
    only: the gap its interaction is taken at); drift_force [N], the floe's own mean drift force in
    its last step (pair forcing only, ``chain_pair``). raft_state:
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
    mean_gap: wp.array2d(dtype=wp.float64)
    drift_force: wp.array(dtype=wp.float64)
    raft_state: wp.array(dtype=wp.int32)


@wp.struct
class FloeForcing:
    """Constants of one floe's Eq. 5 (+ Eq. 15 drift) for a step, read once from the arrays: mass
    [kg], wetted area W [m²], 1/(m(1+c_m)) [1/kg], mooring K [N/m], C [N s/m] and rest position [m]
    (zero K and C for a free floe); the chain's gravity [m/s²], water density [kg/m³], c_d, drift
    M_d [N], κ [1/s], t_m [s]; its envelope t_s [s], β and attenuation [1/m] from origin [m]; its
    forcing model (FORCING_SLOPE or FORCING_POTENTIAL), radiation damping B₁₁ [N s/m] and the
    excitation coefficients [N/m] of its sea's first component (a regular sea's only one), its
    running mean velocity V̄ [m/s] at mean_time [s] (the step's start, set by the RK4 kernel) and
    the memory τ [s] of that mean; under the pair forcing, the excitation coefficients are the
    floe's own among its neighbours and pair_drift [N] its own mean drift force (``chain_pair``;
    zero otherwise)."""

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
    pair_drift: wp.float64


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
    forcing.pair_drift = f64(0.0)
    return forcing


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
def inertia(layout: ChainLayout, floes: Floes, chain: int, f: int):
    """Inertia m (1 + c_m) [kg] of floe f (Eq. 5)."""
    return floes.mass[f] * (f64(1.0) + layout.c_m[chain])
