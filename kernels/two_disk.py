"""The two-disk ensemble kernel: one thread integrates one whole experiment (Sec. III).

Each thread owns one case of the cases table. It integrates Eq. 14 for both disks with
Dormand–Prince 5(4) (adaptive, as ode45) or fixed-step RK4, locates every contact inside the
step on the dense output, applies the restitution impulse of Eq. 12 there, and restarts the
integration, as the paper's Sec. III B describes. The time loop never leaves the device: the
thread accumulates its collision statistics, a bounded event log and optional sampled
trajectories, and writes them once.

State y = (X1, X2, V1, V2): disk centre positions [m] and velocities [m/s].
"""

import numpy as np
import warp as wp

from .build_options import MODULE_OPTIONS
from .contact import collision_velocities, half_chord, pitched_half_chord
from .integrators import dense_state, make_steppers, scaled_error_norm, step_size_factor
from .rafting import (CONTACT_COLLISION, RAFT_BACK_ON_TOP, contact_kind, edge_water, floe_corners, floe_pose,
                      raft_friction_force, raft_normal_force)
from .sliding import (FORCING_PAIR, FORCING_SLOPE, DiskForcing, disk_acceleration, mean_velocity_weight, pair_coupling,
                      pair_forcing_at, radiation_damping_force)
from .waves import sin_cos, wave_envelope, wave_phase

from .precision import real, vec4r

f64 = wp.float64

wp.set_module_options(MODULE_OPTIONS)

METHOD_DOPRI5 = wp.constant(0)
METHOD_RK4 = wp.constant(1)

# Status bits of a case; floewarp.engine turns them into words.
STATUS_NONFINITE = wp.constant(1)
STATUS_EVENT_OVERFLOW = wp.constant(2)
STATUS_MAX_STEPS = wp.constant(4)
STATUS_STEP_UNDERFLOW = wp.constant(8)
STATUS_RESTING_CONTACT = wp.constant(16)
STATUS_RAFT_OVERRUN = wp.constant(32)

# Overwash is sampled on a clock of this many instants per wave period over the steady window
# (an unbiased estimate of the overwashed fraction, resolved to 1/32 of a period per crossing).
OVERWASH_SAMPLES_PER_PERIOD = 32

# Contact search: the closing predicate is tested at CONTACT_SAMPLES evenly spaced points of
# every accepted step (steps are capped at a fraction of the wave period, so the gap cannot
# dip below zero and recover between two samples), then bisected on the dense output.
CONTACT_SAMPLES = wp.constant(4)
CONTACT_BISECTIONS = wp.constant(44)


@wp.struct
class TwoDiskCase:
    """One experiment: forcing of Eq. 14, geometry, restitution and the time windows.

    diameter D [m], restitution ε [-], rest positions X_j(0) [m], duration [s], and
    steady_start [s], the start of the steady window (an integer number of wave periods
    ending at ``duration``) over which separation, drift and surge are averaged; max_step and
    initial_step [s] of the adaptive integrator (fractions of this case's wave period, so a
    case integrates the same way whatever else is in the batch); initial velocities [m/s]
    (zero in the paper, Eq. 8); mean_velocity_1, mean_velocity_2 [m/s]: the disks' running mean
    velocities at mean_time [s] (the potential forcing's radiation damping acts on the velocity
    less them): state the time loop updates, not inputs.

    Rafting and overwash (``kernels.rafting``): thickness T [m] and draft d = m / (ρ W) [m] of
    the disks; edge_barrier (1: the paper's barriers, no rafting; 0: none) of height
    barrier_height [m]; raft_friction μ [-]; overwash_damping [-], the share of the wave's surge
    force an overwashed disk loses (0: off); overwash_interval [s] of the overwash clock (0: off,
    where no water can reach an edge); the
    potential forcing's heave and pitch RAOs per unit amplitude, heave_sin/heave_cos [-] and
    pitch_sin/pitch_cos [rad/m] (zero under the slope forcing, where the disks follow the
    surface). pair_nodes: the gap nodes of the case's row of the pair table (0 unless the pair
    forcing follows the mean gap); mean_gap [m], the pair's running-mean gap between the edges:
    state. raft_state: CONTACT_COLLISION (0) when not rafted, else which disk rides on top:
    state, not input.
    """

    forcing: DiskForcing
    diameter: real
    restitution: real
    rest_position_1: real
    rest_position_2: real
    duration: wp.float64
    steady_start: wp.float64
    max_step: wp.float64
    initial_step: wp.float64
    initial_velocity_1: real
    initial_velocity_2: real
    mean_velocity_1: real
    mean_velocity_2: real
    mean_time: wp.float64
    thickness: real
    draft: real
    edge_barrier: real
    barrier_height: real
    raft_friction: real
    overwash_damping: real
    overwash_interval: wp.float64
    heave_sin: real
    heave_cos: real
    pitch_sin: real
    pitch_cos: real
    pair_nodes: int
    mean_gap: real
    raft_state: int


@wp.struct
class TwoDiskCases:
    """Struct of arrays of the packed cases table; every field has shape (case_count,), SI units."""

    wavenumber: wp.array(dtype=wp.float64)
    omega: wp.array(dtype=wp.float64)
    amplitude: wp.array(dtype=real)
    phase: wp.array(dtype=wp.float64)
    t_s: wp.array(dtype=wp.float64)
    beta: wp.array(dtype=wp.float64)
    coth_kh: wp.array(dtype=real)
    mass: wp.array(dtype=real)
    c_m: wp.array(dtype=real)
    c_d: wp.array(dtype=real)
    wetted_area: wp.array(dtype=real)
    water_density: wp.array(dtype=real)
    gravity: wp.array(dtype=real)
    K: wp.array(dtype=real)
    C: wp.array(dtype=real)
    M_s: wp.array(dtype=real)
    M_d: wp.array(dtype=real)
    kappa: wp.array(dtype=wp.float64)
    t_m: wp.array(dtype=wp.float64)
    diameter: wp.array(dtype=real)
    restitution: wp.array(dtype=real)
    rest_position_1: wp.array(dtype=real)
    rest_position_2: wp.array(dtype=real)
    duration: wp.array(dtype=wp.float64)
    steady_start: wp.array(dtype=wp.float64)
    max_step: wp.array(dtype=wp.float64)
    initial_step: wp.array(dtype=wp.float64)
    initial_velocity_1: wp.array(dtype=real)
    initial_velocity_2: wp.array(dtype=real)
    forcing_model: wp.array(dtype=real)
    surge_damping: wp.array(dtype=real)
    excitation_sin: wp.array(dtype=real)
    excitation_cos: wp.array(dtype=real)
    radiation_memory: wp.array(dtype=wp.float64)
    excitation_sin_2: wp.array(dtype=real)
    excitation_cos_2: wp.array(dtype=real)
    surge_damping_2: wp.array(dtype=real)
    surge_damping_cross: wp.array(dtype=real)
    surge_coupling_11: wp.array(dtype=real)
    surge_coupling_12: wp.array(dtype=real)
    surge_coupling_22: wp.array(dtype=real)
    thickness: wp.array(dtype=real)
    draft: wp.array(dtype=real)
    edge_barrier: wp.array(dtype=real)
    barrier_height: wp.array(dtype=real)
    raft_friction: wp.array(dtype=real)
    overwash_damping: wp.array(dtype=real)
    overwash_interval: wp.array(dtype=wp.float64)
    heave_sin: wp.array(dtype=real)
    heave_cos: wp.array(dtype=real)
    pitch_sin: wp.array(dtype=real)
    pitch_cos: wp.array(dtype=real)
    pair_nodes: wp.array(dtype=real)
    pair_table: wp.array2d(dtype=real)


CASE_COLUMNS = ("amplitude", "phase", "t_s", "beta", "mass", "c_m", "c_d", "water_density", "gravity", "K", "C", "M_s",
                "M_d", "kappa", "t_m", "diameter", "restitution", "duration", "initial_velocity_1", "initial_velocity_2",
                "thickness", "edge_barrier", "barrier_height", "raft_friction", "overwash_damping")
"""Fields of TwoDiskCases copied straight from the cases table's column of the same name."""

DERIVED_FIELDS = ("wavenumber", "omega", "coth_kh", "wetted_area", "rest_position_1", "rest_position_2", "steady_start",
                  "max_step", "initial_step", "draft", "overwash_interval")
"""Fields of TwoDiskCases that ``pack_cases`` derives (dispersion, geometry, windows, steps)."""

POTENTIAL_FIELDS = ("forcing_model", "surge_damping", "excitation_sin", "excitation_cos", "radiation_memory",
                    "heave_sin", "heave_cos", "pitch_sin", "pitch_cos", "excitation_sin_2", "excitation_cos_2",
                    "surge_damping_2", "surge_damping_cross", "surge_coupling_11", "surge_coupling_12",
                    "surge_coupling_22", "pair_nodes")
"""Fields of TwoDiskCases of the potential and pair forcings (``floewarp.hydrodynamics``,
``floewarp.pair_hydrodynamics``; the last eight the pair's alone: pair_nodes > 0 where the pair
forcing follows the running-mean gap through the case's row of ``pair_table``, which
``pack_cases`` takes beside them); c_m carries A₁₁/m there. Zero (the slope forcing) unless
``pack_cases`` is given them."""


def pack_cases(table, wavenumber, omega, coth_kh, steady_start, period, max_step_periods: float,
               potential: dict | None = None, overwash_clock=True) -> dict:
    """The kernel's view of a completed cases table: one contiguous float64 array, shape
    (case_count,), per field of TwoDiskCases, under the field's name.

    table: the completed cases table (``floewarp.validate_cases``; any mapping of column name to
    array); wavenumber [1/m], omega [rad/s], coth_kh [-] from the dispersion relation;
    steady_start [s] of each case's steady window; period [s]; max_step_periods: the step cap in
    wave periods (the first step is a hundredth of it). Every field is a table column of the same
    name (CASE_COLUMNS) or derived here (DERIVED_FIELDS); the struct, this dict and ``load_case``
    agree by construction, which ``upload_cases`` checks. ``potential``: arrays of POTENTIAL_FIELDS
    and ``c_m`` (shape (case_count,)) for a table with potential-forcing cases; absent fields are
    zero, the slope forcing. ``overwash_clock`` (bool, or shape (case_count,)): False where water
    cannot rise over an edge at all (``floewarp.engine.overwash_possible``), which stops the
    overwash clock there (overwash_interval 0).
    """
    packed = {name: np.ascontiguousarray(table[name], dtype=np.float64) for name in CASE_COLUMNS}
    diameter = packed["diameter"]
    period = np.asarray(period, dtype=np.float64)
    packed.update(
        wavenumber=np.ascontiguousarray(wavenumber, dtype=np.float64),
        omega=np.ascontiguousarray(omega, dtype=np.float64),
        coth_kh=np.ascontiguousarray(coth_kh, dtype=np.float64),
        wetted_area=np.pi * diameter**2 / 4.0,  # W = πR² (Eq. 5)
        rest_position_1=np.zeros(len(diameter)),
        rest_position_2=diameter + np.asarray(table["s0"], dtype=np.float64),  # Eq. 8
        steady_start=np.ascontiguousarray(steady_start, dtype=np.float64),
        max_step=max_step_periods * period,
        initial_step=0.01 * max_step_periods * period,
        # d = m / (ρ W): the draft of a floating disk of the case's mass (its freeboard is T − d).
        draft=packed["mass"] / (packed["water_density"] * np.pi * diameter**2 / 4.0),
        overwash_interval=np.where(overwash_clock, period / OVERWASH_SAMPLES_PER_PERIOD, 0.0),
    )
    count = len(diameter)
    potential = {} if potential is None else potential
    unknown = set(potential) - set(POTENTIAL_FIELDS) - {"c_m", "pair_table"}
    if unknown:
        raise ValueError(f"pack_cases: unknown potential-forcing fields {sorted(unknown)}")
    for name in POTENTIAL_FIELDS + ("c_m",):
        if name in potential:
            packed[name] = np.ascontiguousarray(np.broadcast_to(potential[name], (count,)), dtype=np.float64)
        elif name != "c_m":
            packed[name] = np.zeros(count)
    # One column of zeros where no case follows its gap: a 2-D array the kernel never reads.
    packed["pair_table"] = np.ascontiguousarray(potential.get("pair_table", np.zeros((count, 1))), dtype=np.float64)
    return {name: packed[name] for name in TwoDiskCases.vars}


def _field_groups() -> dict:
    """TwoDiskCases' fields but the pair table, by their Warp type: {dtype: [names]}."""
    groups = {}
    for name, var in TwoDiskCases.vars.items():
        if name != "pair_table":
            groups.setdefault(var.type.dtype, []).append(name)
    return groups


class PinnedStaging:
    """Pinned host buffers through which chunks of up to ``capacity`` cases of ``packed``
    (``pack_cases``) go to a GPU: one per field type, one for the pair table and one for the trace
    slots, reused chunk after chunk. Allocating or freeing pinned memory waits for the device, so
    a buffer allocated and dropped per chunk would stall the next chunk's kernel; ``simulate``
    keeps two and alternates (a chunk's copies have ended before its kernel ran, and so before
    the chunk two later is uploaded)."""

    def __init__(self, packed: dict, capacity: int):
        self.capacity = capacity
        self.groups = _field_groups()
        self.fields = {dtype: wp.empty(len(names) * capacity, dtype=dtype, device="cpu", pinned=True)
                       for dtype, names in self.groups.items()}
        self.pair_table = wp.empty(capacity * packed["pair_table"].shape[1], dtype=real, device="cpu", pinned=True)
        self.trajectory_slot = wp.empty(capacity, dtype=wp.int32, device="cpu", pinned=True)

    @staticmethod
    def view(buffer, shape: tuple):
        """The first prod(shape) values of the flat pinned ``buffer``, shaped ``shape`` (contiguous)."""
        return buffer[: int(np.prod(shape))].reshape(shape)


def upload_cases(packed: dict, rows, device, staging: PinnedStaging | None = None, pool=None) -> tuple:
    """TwoDiskCases of the cases ``rows`` (a slice, or an integer array in the order they are to
    run) of ``pack_cases``'s arrays on ``device``, and what must stay alive until the upload has
    finished. Each field takes its struct field's type: float64 for time, frequency, wavenumber and
    phase, ``real`` for the rest (the same in the float64 build). On the CPU the struct's arrays
    alias the packed numpy arrays where the types agree and ``rows`` is a slice (no copy); on a
    GPU the rows are gathered into one pinned host buffer per type (``staging``'s, or new ones)
    and go in one asynchronous copy each, and the fields are rows of those device arrays (gathered
    by ``pool``'s threads where given, a ``concurrent.futures`` executor). The pair
    table, 2-D (one column of zeros without pair cases that follow their gap), is aliased on the
    CPU and copied on its own to a GPU."""
    if set(packed) != set(TwoDiskCases.vars):
        raise AssertionError(f"packed fields {sorted(set(packed) ^ set(TwoDiskCases.vars))} do not match TwoDiskCases")
    cases = TwoDiskCases()
    count = len(packed["diameter"][rows])
    groups = _field_groups()
    table = np.ascontiguousarray(packed["pair_table"][rows], dtype=wp.dtype_to_numpy(real))
    if device.is_cpu:
        cases.pair_table, _ = stage_to_device(table, real, device)
        kept = {}
        for dtype, names in groups.items():
            for name in names:
                kept[name] = np.ascontiguousarray(packed[name][rows], dtype=wp.dtype_to_numpy(dtype))
                setattr(cases, name, wp.array(kept[name], dtype=dtype, device=device, copy=False))
        return cases, (packed, table, kept)
    if staging is None:
        staging = PinnedStaging(packed, count)
    cases.pair_table, _ = stage_to_device(table, real, device, staging.pair_table)
    keep = [staging, cases.pair_table]
    for dtype, names in groups.items():
        pinned = PinnedStaging.view(staging.fields[dtype], (len(names), count))
        host = pinned.numpy()

        def gather(row, host=host, names=names):
            host[row] = packed[names[row]][rows]
        list((pool.map if pool is not None else map)(gather, range(len(names))))
        block = wp.empty((len(names), count), dtype=dtype, device=device)
        wp.copy(block, pinned)
        for row, name in enumerate(names):
            setattr(cases, name, block[row])
        keep.append(block)
    return cases, tuple(keep)


def stage_to_device(values: np.ndarray, dtype, device, pinned=None) -> tuple:
    """``values`` as a Warp array of ``dtype`` on ``device``, and what must stay alive until the copy
    has finished. On the CPU the array aliases ``values`` (nothing to keep); on a GPU ``values``
    goes through a pinned host buffer (``pinned``, flat and at least as large, e.g. a
    ``PinnedStaging`` buffer; else a new one) in one asynchronous copy: a copy from pageable
    memory may wait for the kernels already queued (the next chunk is uploaded while one runs)."""
    if device.is_cpu:
        return wp.array(values, dtype=dtype, device=device, copy=False), None
    if pinned is None:
        pinned = wp.empty(values.size, dtype=dtype, device="cpu", pinned=True)
    staging = PinnedStaging.view(pinned, values.shape)
    staging.numpy()[...] = values
    array = wp.empty(values.shape, dtype=dtype, device=device)
    wp.copy(array, staging)
    return array, pinned


@wp.struct
class IntegratorSettings:
    """Integrator controls shared by every case of a launch.

    method: METHOD_DOPRI5 or METHOD_RK4; rtol [-] and atol [m, m/s] of the error control;
    fixed_step [s] for RK4; max_steps per case (accepted plus rejected); event_capacity, the
    event-log rows per case; resting_speed [m/s], the collision speed below which a contact
    is treated as resting (applied at the end of the step, not logged); sample_interval [s]
    of the trajectory samples; tracking_interval [s] of the simulated tracker (0: off).
    """

    method: int
    rtol: real
    atol: real
    fixed_step: wp.float64
    max_steps: int
    event_capacity: int
    resting_speed: real
    sample_interval: wp.float64
    tracking_interval: wp.float64


def integrator_settings(method: int, rtol: float, atol: float, fixed_step: float, max_steps: int, event_capacity: int,
                        resting_speed: float, sample_interval: float, tracking_interval: float) -> IntegratorSettings:
    """An IntegratorSettings with every field set (the fields' meanings and units are the struct's)."""
    settings = IntegratorSettings()
    settings.method = int(method)
    settings.rtol = rtol
    settings.atol = atol
    settings.fixed_step = fixed_step
    settings.max_steps = int(max_steps)
    settings.event_capacity = int(event_capacity)
    settings.resting_speed = resting_speed
    settings.sample_interval = sample_interval
    settings.tracking_interval = tracking_interval
    return settings


@wp.struct
class TwoDiskOutputs:
    """Per-case results, shape (case_count,) unless stated.

    Counters (int32): collision_count, events_dropped (collisions past event_capacity),
    resting_contacts, status (STATUS_* bits), steps_accepted, steps_rejected.
    Collision statistics [s, m/s]: t_first, t_last, v_col_sum, v_col_max.
    Gap: min_gap [m], the smallest pitch-corrected gap (Eq. 9) seen, including at contact.
    Steady window (t ≥ steady_start) integrals over time: steady_duration [s],
    gap_integral [m s] of the in-plane gap X2 − X1 − D (Eq. 2), midpoint_integral [m s] of the
    midpoint displacement, surge_cos_j / surge_sin_j [m s] of (X_j − X_j(0)) cos ωt / sin ωt,
    surge_trend_j [m s²] of (X_j − X_j(0)) τ, τ the time from the window centre.
    Tracked collision velocities (``Tracker``): tracked_count collisions measured, their sum and
    largest V_col [m/s] as the experiments measure it.
    Rafting and overwash: raft_count, the contacts that began rafting (counted in collision_count
    too); raft_time [s], the steady window's time spent rafted; max_overlap [m], the largest
    overlap of a rafted pair; overwash_samples of the steady window's overwash clock with water
    over an edge of either disk, of clock_samples (overwash_samples_1, _2: of disk 1, of disk 2); friction_work [J], the energy the rafted
    pair's friction dissipated; collision_work [J], the kinetic energy the impulses dissipated.
    Event log, shape (case_count, event_capacity): event_time [s], event_velocity_1 and
    event_velocity_2 [m/s] going into the contact, event_kind (0 a collision, else the
    rafted state it began, ``kernels.rafting``).
    Trajectories, shape (trajectory_count, sample_count) of vec4d (X1, X2, V1, V2), written for
    cases whose trajectory_slot is not −1.
    Scratch, never downloaded (SCRATCH_FIELDS): tracker_ring, shape (TRACK_RING, case_count), the
    tracker's last separations [m] (``Tracker``).

    Every floating-point output is float64 in both working precisions: the float32 build widens
    its values as it writes them, once per case (or per event or sample), so that they leave the
    device as the tables' float64 with no conversion on the host.
    """

    collision_count: wp.array(dtype=wp.int32)
    events_dropped: wp.array(dtype=wp.int32)
    resting_contacts: wp.array(dtype=wp.int32)
    status: wp.array(dtype=wp.int32)
    steps_accepted: wp.array(dtype=wp.int32)
    steps_rejected: wp.array(dtype=wp.int32)
    t_first: wp.array(dtype=wp.float64)
    t_last: wp.array(dtype=wp.float64)
    v_col_sum: wp.array(dtype=wp.float64)
    v_col_max: wp.array(dtype=wp.float64)
    min_gap: wp.array(dtype=wp.float64)
    steady_duration: wp.array(dtype=wp.float64)
    gap_integral: wp.array(dtype=wp.float64)
    midpoint_integral: wp.array(dtype=wp.float64)
    surge_cos_1: wp.array(dtype=wp.float64)
    surge_sin_1: wp.array(dtype=wp.float64)
    surge_cos_2: wp.array(dtype=wp.float64)
    surge_sin_2: wp.array(dtype=wp.float64)
    surge_trend_1: wp.array(dtype=wp.float64)
    surge_trend_2: wp.array(dtype=wp.float64)
    tracked_count: wp.array(dtype=wp.int32)
    v_col_tracked_sum: wp.array(dtype=wp.float64)
    v_col_tracked_max: wp.array(dtype=wp.float64)
    raft_count: wp.array(dtype=wp.int32)
    raft_time: wp.array(dtype=wp.float64)
    max_overlap: wp.array(dtype=wp.float64)
    overwash_samples: wp.array(dtype=wp.int32)
    overwash_samples_1: wp.array(dtype=wp.int32)
    overwash_samples_2: wp.array(dtype=wp.int32)
    clock_samples: wp.array(dtype=wp.int32)
    friction_work: wp.array(dtype=wp.float64)
    collision_work: wp.array(dtype=wp.float64)
    event_time: wp.array2d(dtype=wp.float64)
    event_velocity_1: wp.array2d(dtype=wp.float64)
    event_velocity_2: wp.array2d(dtype=wp.float64)
    event_kind: wp.array2d(dtype=wp.float64)
    trajectory_slot: wp.array(dtype=wp.int32)
    trajectory: wp.array2d(dtype=wp.vec4d)
    tracker_ring: wp.array2d(dtype=real)


EVENT_FIELDS = ("event_time", "event_velocity_1", "event_velocity_2", "event_kind")
SCRATCH_FIELDS = ("tracker_ring",)


def allocate_outputs(count: int, event_capacity: int, trajectory_slot, sample_count: int, device,
                     tracking: bool = True, traced: int | None = None) -> TwoDiskOutputs:
    """TwoDiskOutputs for ``count`` cases on ``device``. The kernel writes every per-case output,
    so those start uninitialised (zeroing them costs as much as a short run on a CPU); only the
    trajectories, of which failed cases leave a tail, start at zero. trajectory_slot: int32
    array, shape (count,), row of each case in the trajectory array or −1. ``tracking``: whether
    the simulated tracker runs (a tracking interval above 0); without it the tracker's ring, which
    the kernel then never touches, is one column instead of one per case. ``trajectory_slot`` may
    be a Warp array on ``device`` already (``stage_to_device``) with ``traced`` its rows >= 0."""
    out = TwoDiskOutputs()
    if traced is None:
        traced = int(np.count_nonzero(np.asarray(trajectory_slot) >= 0))
    for name, var in TwoDiskOutputs.vars.items():
        if name in EVENT_FIELDS:
            setattr(out, name, wp.empty((count, max(event_capacity, 1)), dtype=var.type.dtype, device=device))
        elif name == "trajectory_slot":
            out.trajectory_slot = (trajectory_slot if isinstance(trajectory_slot, wp.array) else
                                   wp.array(np.asarray(trajectory_slot, dtype=np.int32), dtype=wp.int32, device=device))
        elif name == "trajectory":
            out.trajectory = wp.zeros((max(traced, 1), sample_count), dtype=wp.vec4d, device=device)
        elif name == "tracker_ring":
            out.tracker_ring = wp.empty((TRACK_RING, max(count, 1) if tracking else 1), dtype=real, device=device)
        else:
            setattr(out, name, wp.empty(count, dtype=var.type.dtype, device=device))
    return out


@wp.kernel
def compact_events(out: TwoDiskOutputs, event_capacity: int, offsets: wp.array(dtype=wp.int64),
                   event_time: wp.array(dtype=wp.float64), event_velocity_1: wp.array(dtype=wp.float64),
                   event_velocity_2: wp.array(dtype=wp.float64), event_kind: wp.array(dtype=wp.float64)):
    """Gather each case's logged events (min(collision_count, event_capacity) rows of the event
    log) into flat arrays at the case's offset, so that only logged events leave the device."""
    i = wp.tid()
    logged = wp.min(out.collision_count[i], event_capacity)
    start = offsets[i]
    for k in range(logged):
        event_time[start + wp.int64(k)] = out.event_time[i, k]
        event_velocity_1[start + wp.int64(k)] = out.event_velocity_1[i, k]
        event_velocity_2[start + wp.int64(k)] = out.event_velocity_2[i, k]
        event_kind[start + wp.int64(k)] = out.event_kind[i, k]


def event_offsets(collision_count: np.ndarray, event_capacity: int) -> np.ndarray:
    """The first row of each case's logged events in the compacted log, int64, shape (cases + 1,):
    each case logs min(collision_count, event_capacity) of them."""
    logged = np.minimum(collision_count.astype(np.int64), event_capacity)
    offsets = np.zeros(len(logged) + 1, dtype=np.int64)
    np.cumsum(logged, out=offsets[1:])
    return offsets


def _per_case_fields() -> list:
    """The outputs ``download_outputs`` returns a value of per case."""
    return [name for name in TwoDiskOutputs.vars
            if name not in EVENT_FIELDS + SCRATCH_FIELDS and name not in ("trajectory", "trajectory_slot")]


def download_outputs(out: TwoDiskOutputs, count: int, event_capacity: int, device) -> dict:
    """The per-case outputs of one launch as numpy arrays, shape (count,), and its logged events
    compacted on the device (``compact_events``): event_time, event_velocity_1/2, event_kind flat in case
    order, event_offset (int64, shape (count + 1,)) the first row of each case's events."""
    raw = {name: getattr(out, name).numpy() for name in _per_case_fields()}
    offsets = event_offsets(raw["collision_count"], event_capacity)
    total = int(offsets[-1])
    flat = {name: wp.empty(max(total, 1), dtype=TwoDiskOutputs.vars[name].type.dtype, device=device)
            for name in EVENT_FIELDS}
    if total:
        wp.launch(compact_events, dim=count, device=device,
                  inputs=[out, int(event_capacity), wp.array(offsets[:-1], dtype=wp.int64, device=device),
                          flat["event_time"], flat["event_velocity_1"], flat["event_velocity_2"], flat["event_kind"]])
    for name in EVENT_FIELDS:
        raw[name] = flat[name].numpy()[:total]
    raw["event_offset"] = offsets
    raw["trajectory"] = out.trajectory.numpy()
    return raw


class PinnedOutputs:
    """Pinned host buffers that chunks of up to ``capacity`` cases come back to the host through
    (``start_download``), reused chunk after chunk, with the event log's grown as a chunk needs.
    Copies into pinned memory are asynchronous, so a chunk's outputs can be queued to come back
    ahead of the next chunk's kernel, and read while that kernel runs."""

    def __init__(self, capacity: int):
        self.fields = {name: wp.empty(capacity, dtype=TwoDiskOutputs.vars[name].type.dtype, device="cpu", pinned=True)
                       for name in _per_case_fields()}
        self.offsets = wp.empty(capacity, dtype=wp.int64, device="cpu", pinned=True)
        self.events, self.event_rows = {}, 0

    def event_buffers(self, total: int) -> dict:
        """The pinned event-log buffers, at least ``total`` rows each (grown, doubling, where not)."""
        if total > self.event_rows:
            self.event_rows = max(total, 2 * self.event_rows)
            self.events = {name: wp.empty(self.event_rows, dtype=TwoDiskOutputs.vars[name].type.dtype, device="cpu",
                                          pinned=True) for name in EVENT_FIELDS}
        return self.events


def start_download(out: TwoDiskOutputs, count: int, event_capacity: int, device, pinned: PinnedOutputs,
                   traced: int):
    """``download_outputs`` on a GPU through ``pinned``, in two halves around the next launch: the
    per-case outputs are copied back at once (waiting for the kernel), the event log is compacted
    and its copy queued, and a ``finish_download`` of the returned pending download gives the raw
    dict, after the next chunk's kernel has been queued behind those copies. ``traced``: the
    chunk's traced cases (their samples come back at once; none, and none are copied)."""
    for name, buffer in pinned.fields.items():
        wp.copy(buffer[:count], getattr(out, name))
    wp.synchronize_stream(wp.get_stream(device))
    # Only the collision counts are read before the next launch (they place the events); the rest
    # is copied out of the pinned buffers by finish_download, while that kernel runs.
    raw = {"collision_count": pinned.fields["collision_count"].numpy()[:count].copy()}
    offsets = event_offsets(raw["collision_count"], event_capacity)
    total = int(offsets[-1])
    copies = {}
    if total:
        device_offsets, _ = stage_to_device(offsets[:-1], wp.int64, device, pinned.offsets)
        flat = {name: wp.empty(total, dtype=TwoDiskOutputs.vars[name].type.dtype, device=device) for name in EVENT_FIELDS}
        wp.launch(compact_events, dim=count, device=device,
                  inputs=[out, int(event_capacity), device_offsets, flat["event_time"], flat["event_velocity_1"],
                          flat["event_velocity_2"], flat["event_kind"]])
        buffers = pinned.event_buffers(total)
        for name in EVENT_FIELDS:
            wp.copy(buffers[name][:total], flat[name])
            copies[name] = buffers[name]
        copies["_keep"] = (out, flat, device_offsets)
    raw["event_offset"] = offsets
    raw["trajectory"] = out.trajectory.numpy() if traced else np.zeros((0,) + tuple(out.trajectory.shape[1:]) + (4,))
    return raw, pinned, count, copies, total, wp.get_stream(device).record_event()


def finish_download(pending) -> dict:
    """The raw dict of a ``start_download``, once its queued copies have ended."""
    raw, pinned, count, copies, total, done = pending
    for name, buffer in pinned.fields.items():
        if name not in raw:
            raw[name] = buffer.numpy()[:count].copy()
    wp.synchronize_event(done)
    for name in EVENT_FIELDS:
        raw[name] = (copies[name].numpy()[:total].copy() if total else
                     np.zeros(0, dtype=wp.dtype_to_numpy(TwoDiskOutputs.vars[name].type.dtype)))
    return raw


@wp.func
def load_case(cases: TwoDiskCases, i: int):
    """Gather case i of the struct of arrays into one TwoDiskCase value."""
    case = TwoDiskCase()
    case.forcing.wavenumber = cases.wavenumber[i]
    case.forcing.omega = cases.omega[i]
    case.forcing.amplitude = cases.amplitude[i]
    case.forcing.phase = cases.phase[i]
    case.forcing.t_s = cases.t_s[i]
    case.forcing.beta = cases.beta[i]
    case.forcing.coth_kh = cases.coth_kh[i]
    case.forcing.mass = cases.mass[i]
    case.forcing.c_m = cases.c_m[i]
    case.forcing.c_d = cases.c_d[i]
    case.forcing.wetted_area = cases.wetted_area[i]
    case.forcing.water_density = cases.water_density[i]
    case.forcing.gravity = cases.gravity[i]
    case.forcing.K = cases.K[i]
    case.forcing.C = cases.C[i]
    case.forcing.M_s = cases.M_s[i]
    case.forcing.M_d = cases.M_d[i]
    case.forcing.kappa = cases.kappa[i]
    case.forcing.t_m = cases.t_m[i]
    case.forcing.forcing_model = cases.forcing_model[i]
    case.forcing.surge_damping = cases.surge_damping[i]
    case.forcing.excitation_sin = cases.excitation_sin[i]
    case.forcing.excitation_cos = cases.excitation_cos[i]
    case.forcing.radiation_memory = cases.radiation_memory[i]
    case.forcing.excitation_sin_2 = cases.excitation_sin_2[i]
    case.forcing.excitation_cos_2 = cases.excitation_cos_2[i]
    case.forcing.surge_damping_2 = cases.surge_damping_2[i]
    case.forcing.surge_damping_cross = cases.surge_damping_cross[i]
    case.forcing.surge_coupling_11 = cases.surge_coupling_11[i]
    case.forcing.surge_coupling_12 = cases.surge_coupling_12[i]
    case.forcing.surge_coupling_22 = cases.surge_coupling_22[i]
    case.mean_velocity_1 = real(0.0)
    case.mean_velocity_2 = real(0.0)
    case.mean_time = f64(0.0)
    case.diameter = cases.diameter[i]
    case.restitution = cases.restitution[i]
    case.rest_position_1 = cases.rest_position_1[i]
    case.rest_position_2 = cases.rest_position_2[i]
    case.duration = cases.duration[i]
    case.steady_start = cases.steady_start[i]
    case.max_step = cases.max_step[i]
    case.initial_step = cases.initial_step[i]
    case.initial_velocity_1 = cases.initial_velocity_1[i]
    case.initial_velocity_2 = cases.initial_velocity_2[i]
    case.thickness = cases.thickness[i]
    case.draft = cases.draft[i]
    case.edge_barrier = cases.edge_barrier[i]
    case.barrier_height = cases.barrier_height[i]
    case.raft_friction = cases.raft_friction[i]
    case.overwash_damping = cases.overwash_damping[i]
    case.overwash_interval = cases.overwash_interval[i]
    case.heave_sin = cases.heave_sin[i]
    case.heave_cos = cases.heave_cos[i]
    case.pitch_sin = cases.pitch_sin[i]
    case.pitch_cos = cases.pitch_cos[i]
    case.pair_nodes = int(cases.pair_nodes[i])
    case.mean_gap = case.rest_position_2 - case.rest_position_1 - case.diameter
    case.raft_state = CONTACT_COLLISION
    # A gap below zero at rest (s0 < 0, floes without barriers only) starts the pair rafted,
    # disk 1 on top.
    if case.edge_barrier == real(0.0) and case.rest_position_2 - case.rest_position_1 < case.diameter:
        case.raft_state = RAFT_BACK_ON_TOP
    return case


@wp.func
def contact_gap(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """Gap X_2f − X_1r [m] between the pitch-corrected closest edges (Eqs. 2, 9, 10); ≤ 0 is contact
    (and, for a rafted pair, minus its overlap)."""
    f = case.forcing
    half_1 = pitched_half_chord(
        case.diameter, y[0], t, f.amplitude, f.t_s, f.beta, f.wavenumber, f.omega, f.phase
    )
    half_2 = pitched_half_chord(
        case.diameter, y[1], t, f.amplitude, f.t_s, f.beta, f.wavenumber, f.omega, f.phase
    )
    return (y[1] - half_2) - (y[0] + half_1)


@wp.func
def disk_pose(case: TwoDiskCase, t: wp.float64, x: real):
    """(envelope â [m], heave ζ [m], slope tan Θ [-]) of a disk centred at x [m] at time t [s]:
    following the surface under the slope forcing, from the RAOs under the potential forcing
    (``rafting.floe_pose``)."""
    f = case.forcing
    envelope = wave_envelope(t, f.amplitude, f.t_s, f.beta)
    sin_theta, cos_theta = sin_cos(wave_phase(x, t, f.wavenumber, f.omega, f.phase))
    heave, slope = floe_pose(envelope, f.wavenumber, sin_theta, cos_theta, f.forcing_model == FORCING_SLOPE,
                             case.heave_sin, case.heave_cos, case.pitch_sin, case.pitch_cos)
    return envelope, heave, slope


@wp.func
def classify_contact(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """The kind of the contact of state y at time t (``rafting.contact_kind``): disk 1's front
    face against disk 2's back face, each disk posed by ``disk_pose``. Disks with edge barriers
    always collide."""
    if case.edge_barrier != real(0.0):
        return CONTACT_COLLISION
    _envelope_1, heave_1, slope_1 = disk_pose(case, t, y[0])
    _envelope_2, heave_2, slope_2 = disk_pose(case, t, y[1])
    _bb1, _bt1, front_bottom_1, front_top_1 = floe_corners(y[0], heave_1, slope_1, case.diameter, case.thickness,
                                                           case.draft)
    back_bottom_2, back_top_2, _fb2, _ft2 = floe_corners(y[1], heave_2, slope_2, case.diameter, case.thickness,
                                                         case.draft)
    return contact_kind(front_bottom_1, front_top_1, back_bottom_2, back_top_2)


@wp.func
def disk_freeboards(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """Freeboards [m] of disks 1 and 2: T − d, less (for the floe beneath) or plus (for the
    rider) d L / D while rafted with overlap L, the rider's weight shifted onto the lower floe."""
    freeboard_1 = case.thickness - case.draft
    freeboard_2 = freeboard_1
    if case.raft_state != CONTACT_COLLISION:
        shift = case.draft * wp.min(wp.max(-contact_gap(case, t, y) / case.diameter, real(0.0)), real(1.0))
        if case.raft_state == RAFT_BACK_ON_TOP:
            freeboard_1 += shift
            freeboard_2 -= shift
        else:
            freeboard_1 -= shift
            freeboard_2 += shift
    return freeboard_1, freeboard_2


@wp.func
def edge_excess(case: TwoDiskCase, t: wp.float64, x: real, freeboard: real):
    """How far [m] the water at the wetter edge of a disk centred at x rises above its freeboard
    (plus the barrier's height, with barriers): > 0 is overwash (Skene et al. 2015)."""
    f = case.forcing
    envelope, heave, slope = disk_pose(case, t, x)
    half = half_chord(case.diameter, slope)
    back, _cb = sin_cos(wave_phase(x - half, t, f.wavenumber, f.omega, f.phase))
    front, _cf = sin_cos(wave_phase(x + half, t, f.wavenumber, f.omega, f.phase))
    return edge_water(envelope * back, envelope * front, heave, slope, half) - freeboard - case.edge_barrier * case.barrier_height


@wp.func
def overwash_excess(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """(``edge_excess`` of disk 1, of disk 2) [m] at state y and time t."""
    freeboard_1, freeboard_2 = disk_freeboards(case, t, y)
    return edge_excess(case, t, y[0], freeboard_1), edge_excess(case, t, y[1], freeboard_2)


@wp.func
def raft_friction(case: TwoDiskCase, t: wp.float64, y: vec4r, acceleration_1: real,
                  acceleration_2: real):
    """Friction [N] on disk 1 of the rafted pair at state y (disk 2 feels its opposite): Coulomb
    with μ = raft_friction and the rider's weight on the overlap as the normal force
    (``rafting.raft_normal_force``, ``rafting.raft_friction_force``)."""
    inertia = case.forcing.mass * (real(1.0) + case.forcing.c_m)
    normal = raft_normal_force(case.forcing.mass, case.forcing.gravity, -contact_gap(case, t, y), case.diameter)
    return raft_friction_force(acceleration_1, acceleration_2, y[2], y[3], inertia, inertia, normal,
                               case.raft_friction)


@wp.func
def running_means(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """The disks' running mean velocities V̄ [m/s] at time t inside a step: from their last update,
    dV̄/dt = (V − V̄)/τ (the potential forcing's radiation damping acts on V − V̄)."""
    mean_1 = case.mean_velocity_1
    mean_2 = case.mean_velocity_2
    if case.forcing.forcing_model != FORCING_SLOPE:
        lag = real((t - case.mean_time) / case.forcing.radiation_memory)
        mean_1 += lag * (y[2] - mean_1)
        mean_2 += lag * (y[3] - mean_2)
    return mean_1, mean_2


@wp.func
def disk_accelerations(case: TwoDiskCase, t: wp.float64, y: vec4r, wave_factor_1: real,
                       wave_factor_2: real):
    """(Ẍ1, Ẍ2) [m/s²] of Eq. 14 for y = (X1, X2, V1, V2), each disk's wave force scaled by its
    wave factor (1, or 1 − overwash_damping while overwashed)."""
    f = case.forcing
    mean_1, mean_2 = running_means(case, t, y)
    radiation_1 = radiation_damping_force(f.surge_damping, y[2], mean_1)
    radiation_2 = radiation_damping_force(f.surge_damping, y[3], mean_2)
    excitation_sin_2 = f.excitation_sin
    excitation_cos_2 = f.excitation_cos
    if f.forcing_model == FORCING_PAIR:
        # Each disk its own excitation and damping, and the other's radiation through B₁₂.
        radiation_1 += radiation_damping_force(f.surge_damping_cross, y[3], mean_2)
        radiation_2 = radiation_damping_force(f.surge_damping_2, y[3], mean_2) + radiation_damping_force(
            f.surge_damping_cross, y[2], mean_1)
        excitation_sin_2 = f.excitation_sin_2
        excitation_cos_2 = f.excitation_cos_2
    acceleration_1 = disk_acceleration(f, t, y[0], y[2], case.rest_position_1, real(-1.0), f.excitation_sin,
                                       f.excitation_cos, radiation_1, wave_factor_1)
    acceleration_2 = disk_acceleration(f, t, y[1], y[3], case.rest_position_2, real(1.0), excitation_sin_2,
                                       excitation_cos_2, radiation_2, wave_factor_2)
    if f.forcing_model == FORCING_PAIR:
        acceleration_1, acceleration_2 = pair_coupling(f, acceleration_1, acceleration_2)
    return acceleration_1, acceleration_2


@wp.func
def two_disk_rhs(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """dy/dt = (V1, V2, Ẍ1, Ẍ2) of Eq. 14 for y = (X1, X2, V1, V2), with the Coulomb friction
    between the disks while they are rafted (``raft_friction``). The running mean velocities V̄ of
    the potential forcing follow dV̄/dt = (V − V̄)/τ from their last update, inside a step; with
    ``overwash_damping`` an overwashed disk's wave force is cut by it."""
    factor_1 = real(1.0)
    factor_2 = real(1.0)
    if case.overwash_damping > real(0.0):
        excess_1, excess_2 = overwash_excess(case, t, y)
        if excess_1 > real(0.0):
            factor_1 = real(1.0) - case.overwash_damping
        if excess_2 > real(0.0):
            factor_2 = real(1.0) - case.overwash_damping
    acceleration_1, acceleration_2 = disk_accelerations(case, t, y, factor_1, factor_2)
    if case.raft_state != CONTACT_COLLISION:
        force = raft_friction(case, t, y, acceleration_1, acceleration_2)
        inertia = case.forcing.mass * (real(1.0) + case.forcing.c_m)
        acceleration_1 += force / inertia
        acceleration_2 -= force / inertia
    return vec4r(y[2], y[3], acceleration_1, acceleration_2)


@wp.func
def plain_rhs(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """``two_disk_rhs`` of a case that is not rafted and has no overwash damping (every case with
    barriers, and most without): the same arithmetic without those two branches, so that the
    hot path of Eq. 14 stays the size it was before rafting (the CPU compiler keeps it inline)."""
    acceleration_1, acceleration_2 = disk_accelerations(case, t, y, real(1.0), real(1.0))
    return vec4r(y[2], y[3], acceleration_1, acceleration_2)


@wp.func
def free_accelerations(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """(Ẍ1, Ẍ2) [m/s²] of Eq. 14 without the rafted pair's friction: ``two_disk_rhs`` of the
    case as if not rafted."""
    free = case
    free.raft_state = CONTACT_COLLISION
    dydt = two_disk_rhs(free, t, y)
    return dydt[2], dydt[3]


@wp.func
def friction_power(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """Power [W] the rafted pair's friction dissipates at state y: −F (V1 − V2) ≥ 0."""
    acceleration_1, acceleration_2 = free_accelerations(case, t, y)
    return -raft_friction(case, t, y, acceleration_1, acceleration_2) * (y[2] - y[3])


two_disk_dopri5_step, two_disk_rk4_step = make_steppers(two_disk_rhs, TwoDiskCase, vec4r)
plain_dopri5_step, plain_rk4_step = make_steppers(plain_rhs, TwoDiskCase, vec4r)


@wp.func
def slope_rhs(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """``plain_rhs`` of a case under the slope forcing (the lean build's, ``lean_cases``): the same
    arithmetic without the running means and the potential and pair forcings' terms (each disk's
    ``disk_acceleration`` at full wave force with no excitation or radiation)."""
    f = case.forcing
    zero = real(0.0)
    return vec4r(y[2], y[3], disk_acceleration(f, t, y[0], y[2], case.rest_position_1, real(-1.0), zero, zero, zero,
                                                  real(1.0)),
                    disk_acceleration(f, t, y[1], y[3], case.rest_position_2, real(1.0), zero, zero, zero, real(1.0)))


slope_dopri5_step, slope_rk4_step = make_steppers(slope_rhs, TwoDiskCase, vec4r)


@wp.func
def needs_full_rhs(case: TwoDiskCase):
    """Whether a step must take ``two_disk_rhs`` (rafted, or overwash damping on) rather than
    ``plain_rhs``."""
    return case.raft_state != CONTACT_COLLISION or case.overwash_damping > real(0.0)


@wp.func
def is_colliding(case: TwoDiskCase, t: wp.float64, y: vec4r):
    """True where the edges touch or overlap and disk 1 moves toward disk 2 (V1 > V2)."""
    # Called at the end of every accepted step. The pitched gap is never below the in-plane one
    # (half chords are at most D/2), so a pair that is parting, or whose in-plane gap is open,
    # cannot be colliding: the pitched gap's two cosines and square roots are skipped there,
    # without changing the answer.
    if y[2] <= y[3] or y[1] - y[0] - case.diameter > real(0.0):
        return False
    return contact_gap(case, t, y) <= real(0.0)


@wp.func
def next_stop(case: TwoDiskCase, t: wp.float64):
    """The next time [s] a step must land on: the end of the transient t_s, the start of the
    steady window, or the end of the record, whichever comes first after t."""
    stop = case.duration
    if case.forcing.t_s > t and case.forcing.t_s < stop:
        stop = case.forcing.t_s
    if case.steady_start > t and case.steady_start < stop:
        stop = case.steady_start
    return stop


@wp.func
def steady_integrand(case: TwoDiskCase, t: wp.float64, y: vec4r, cos_wt: real, sin_wt: real):
    """Integrands over the steady window at one instant t [s], with d_j = X_j − X_j(0), τ = t −
    (window centre) and cos_wt, sin_wt = cos ωt, sin ωt: (in-plane gap X2 − X1 − D [m], midpoint
    displacement [m], d1 cos ωt, d1 sin ωt [m]) and (d2 cos ωt, d2 sin ωt [m], d1 τ, d2 τ [m s]). They
    give the least-squares fit d_j ≈ c0 + c1 τ + A cos ωt + B sin ωt, i.e. surge free of slow drift."""
    displacement_1 = y[0] - case.rest_position_1
    displacement_2 = y[1] - case.rest_position_2
    gap = y[1] - y[0] - case.diameter
    midpoint = real(0.5) * (displacement_1 + displacement_2)
    tau = real(t - f64(0.5) * (case.steady_start + case.duration))
    return vec4r(gap, midpoint, displacement_1 * cos_wt, displacement_1 * sin_wt), vec4r(
        displacement_2 * cos_wt, displacement_2 * sin_wt, displacement_1 * tau, displacement_2 * tau
    )


@wp.func
def add_to_output(values: wp.array(dtype=wp.float64), i: int, increment: real):
    """values[i] += increment for a sum the kernel keeps in its float64 outputs as it goes, summed in
    the working precision (``real``), as a sum the thread held would be (the float32 build rounds
    it to float32 at each addition)."""
    values[i] = f64(real(values[i]) + increment)


@wp.func
def raise_output(values: wp.array(dtype=wp.float64), i: int, value: real):
    """values[i] = max(values[i], value) for a largest value the kernel keeps in its outputs."""
    values[i] = f64(wp.max(real(values[i]), value))


# The simulated tracker: the paper's V_col comes from linear fits of the TRACK_WINDOW (10) samples
# of 200 Hz tracks before the contact sample, the sample of smallest gap (Sec. II C). V_col =
# ½|V1 − V2| needs only the slope of the separation X2 − X1 (a least-squares slope is linear in the
# data), so the tracker keeps the last TRACK_RING separations in a ring. The ring is the case's
# column of a device array (TwoDiskOutputs.tracker_ring), written once per sample, not a vector the
# thread carries: held across every step, eleven values the GPU's registers had no room for went to
# local memory and were moved there at each sample (a shift register), and a ring indexed at run time
# would sit in local memory too. Column-major, so that a warp's threads write one row together.
TRACK_WINDOW = wp.constant(10)
TRACK_RING = wp.constant(11)


@wp.struct
class Tracker:
    """A simulated 200 Hz tracker of one case: how many of the last TRACK_RING samples of the
    separation X2 − X1 [m] it holds (sample n in row n mod TRACK_RING of the case's column of
    TwoDiskOutputs.tracker_ring), the index n of the next sample time n × interval, and a collision
    waiting for the sample after it (``pending``). The tracked V_col's sum, largest [m/s] and count
    go to the case's outputs as they come (v_col_tracked_sum, v_col_tracked_max, tracked_count)."""

    held: int
    next_index: int
    pending: int


@wp.func
def tracked_slope(ring: wp.array2d(dtype=real), i: int, newest: int, end: int, samples: int, interval: wp.float64):
    """Slope [m/s] of the least-squares line through the ``samples`` evenly spaced samples of case
    i's ring that end ``TRACK_RING − 1 − end`` samples before sample ``newest`` (end = TRACK_RING − 1:
    the newest): position j = 0 … TRACK_RING − 1 of the last TRACK_RING samples, oldest first, is
    sample newest − (TRACK_RING − 1) + j, in row (newest + 1 + j) mod TRACK_RING."""
    first = end - samples + 1
    centre = real(samples - 1) * real(0.5)
    numerator = real(0.0)
    denominator = real(0.0)
    for j in range(11):
        if j >= first and j <= end:
            weight = real(j - first) - centre
            numerator += weight * ring[(newest + 1 + j) % TRACK_RING, i]
            denominator += weight * weight
    return numerator / (denominator * real(interval))


@wp.func
def track(tracker: Tracker, out: TwoDiskOutputs, i: int, case: TwoDiskCase, interval: wp.float64, x1: real, x2: real):
    """Take one tracker sample at positions x1, x2 [m] into case i's ring. If a collision waits for
    it (it came after the sample before this one), the contact sample is whichever of this sample
    and the one before has the smaller in-plane gap, and the disks' velocities are the slopes of the
    TRACK_WINDOW samples before it: V_col = ½|V1 − V2|, the slope of the separation, into case i's
    outputs."""
    ring = out.tracker_ring
    newest = tracker.next_index
    ring[newest % TRACK_RING, i] = x2 - x1
    tracker.held = wp.min(tracker.held + 1, TRACK_RING)
    tracker.next_index += 1
    if tracker.pending != 0:
        gap_after = x2 - x1 - case.diameter
        gap_before = ring[(newest + TRACK_RING - 1) % TRACK_RING, i] - case.diameter
        end = int(9)
        available = tracker.held - 1
        if gap_after >= gap_before:
            end = int(8)
            available = tracker.held - 2
        samples = wp.min(TRACK_WINDOW, available)
        if samples >= 2:
            v_col = real(0.5) * wp.abs(tracked_slope(ring, i, newest, end, samples, interval))
            add_to_output(out.v_col_tracked_sum, i, v_col)
            raise_output(out.v_col_tracked_max, i, v_col)
            out.tracked_count[i] = out.tracked_count[i] + 1
        tracker.pending = 0
    return tracker


@wp.func
def track_step(tracker: Tracker, out: TwoDiskOutputs, i: int, case: TwoDiskCase, interval: wp.float64,
               t: wp.float64, t_end: wp.float64, h_step: wp.float64, y: vec4r, q1: vec4r, q2: vec4r, q3: vec4r,
               q4: vec4r):
    """Take the tracker samples that fall in the accepted part [t, t_end] of a step, on its dense
    output, into case i's ring."""
    if interval <= f64(0.0):
        return tracker
    while f64(tracker.next_index) * interval <= t_end:
        theta = real((f64(tracker.next_index) * interval - t) / h_step)
        state = dense_state(y, q1, q2, q3, q4, theta)
        tracker = track(tracker, out, i, case, interval, state[0], state[1])
    return tracker


@wp.func
def start_raft_outputs(out: TwoDiskOutputs, i: int):
    """Zero case i's rafting and overwash outputs: the steady window's rafted time [s], the largest
    rafted overlap [m], the friction's work [J], and the overwash clock's samples, those with water
    over an edge of either disk, of disk 1 and of disk 2. They are kept in the outputs as the
    integration goes, not in the thread: touched only while rafted or on the clock's ticks, they
    were values held across every step (on a GPU, registers spilled to local memory)."""
    out.raft_time[i] = f64(0.0)
    out.max_overlap[i] = f64(0.0)
    out.friction_work[i] = f64(0.0)
    out.clock_samples[i] = 0
    out.overwash_samples[i] = 0
    out.overwash_samples_1[i] = 0
    out.overwash_samples_2[i] = 0


@wp.func
def locate_raft_end(case: TwoDiskCase, t: wp.float64, h_step: wp.float64, y: vec4r, q1: vec4r, q2: vec4r,
                    q3: vec4r, q4: vec4r, max_overlap: real):
    """Phase 1 of a rafted step: where the overlap returns to zero inside [t, t + h_step] (the
    relative surge has separated the pair), on CONTACT_SAMPLES points of the dense output then
    CONTACT_BISECTIONS bisections, as ``locate_contact``. Returns (ends, theta_end, max_overlap):
    theta_end ∈ (0, 1] the step fraction of the end (1 without one), max_overlap [m] updated with
    the overlaps seen before it."""
    theta_end = real(1.0)
    ends = bool(False)
    theta_before = real(0.0)
    for sample in range(1, CONTACT_SAMPLES + 1):
        theta = real(sample) / real(CONTACT_SAMPLES)
        gap = contact_gap(case, t + f64(theta) * h_step, dense_state(y, q1, q2, q3, q4, theta))
        if gap > real(0.0):
            low = theta_before
            high = theta
            for _bisection in range(CONTACT_BISECTIONS):
                middle = real(0.5) * (low + high)
                if contact_gap(case, t + f64(middle) * h_step, dense_state(y, q1, q2, q3, q4, middle)) > real(0.0):
                    high = middle
                else:
                    low = middle
            theta_end = high
            ends = True
            break
        max_overlap = wp.max(max_overlap, -gap)
        theta_before = theta
    return ends, theta_end, max_overlap


@wp.func
def raft_increment(case: TwoDiskCase, t: wp.float64, t_end: wp.float64, theta_end: real, y: vec4r,
                   y_end: vec4r, q1: vec4r, q2: vec4r, q3: vec4r, q4: vec4r):
    """Work [J] of the rafted pair's friction over the accepted part [t, t_end] of a step, by
    Simpson's rule on the dense output (``friction_power``)."""
    middle = dense_state(y, q1, q2, q3, q4, real(0.5) * theta_end)
    return real((t_end - t) / f64(6.0)) * (friction_power(case, t, y) + real(4.0) * friction_power(
        case, f64(0.5) * (t + t_end), middle) + friction_power(case, t_end, y_end))


@wp.func
def overwash_step(out: TwoDiskOutputs, i: int, clock_index: int, case: TwoDiskCase, t: wp.float64,
                  t_end: wp.float64, h_step: wp.float64, y: vec4r, q1: vec4r, q2: vec4r, q3: vec4r, q4: vec4r):
    """The overwash clock's samples steady_start + n × overwash_interval (n from ``clock_index``,
    the last half an interval before the end) that fall in [t, t_end] of a step: each counts in case
    i's outputs, and counts as overwashed when water rises over an edge of either disk
    (``overwash_excess``). Returns the index of the clock's next sample."""
    while True:
        t_sample = case.steady_start + f64(clock_index) * case.overwash_interval
        if t_sample > t_end or t_sample > case.duration - f64(0.5) * case.overwash_interval:
            break
        if t_sample >= t:
            excess_1, excess_2 = overwash_excess(case, t_sample, dense_state(y, q1, q2, q3, q4, real((t_sample - t) / h_step)))
            out.clock_samples[i] = out.clock_samples[i] + 1
            if excess_1 > real(0.0) or excess_2 > real(0.0):
                out.overwash_samples[i] = out.overwash_samples[i] + 1
            if excess_1 > real(0.0):
                out.overwash_samples_1[i] = out.overwash_samples_1[i] + 1
            if excess_2 > real(0.0):
                out.overwash_samples_2[i] = out.overwash_samples_2[i] + 1
        clock_index += 1
    return clock_index


@wp.func
def locate_contact(case: TwoDiskCase, t: wp.float64, h_step: wp.float64, y: vec4r, q1: vec4r, q2: vec4r,
                   q3: vec4r, q4: vec4r, min_gap: real):
    """Phase 1 of a step: the first contact inside the accepted step [t, t + h_step] (Sec. III B).

    Tests the closing predicate (Eq. 9's gap ≤ 0 while approaching) at CONTACT_SAMPLES points of
    the dense output, then bisects the first bracket CONTACT_BISECTIONS times. Returns (collided,
    theta_end, min_gap): theta_end ∈ (0, 1] the step fraction of the contact (1 without one),
    min_gap [m] updated with the gaps seen before it."""
    theta_end = real(1.0)
    collided = bool(False)
    theta_before = real(0.0)
    for sample in range(1, CONTACT_SAMPLES + 1):
        theta = real(sample) / real(CONTACT_SAMPLES)
        y_sample = dense_state(y, q1, q2, q3, q4, theta)
        t_sample = t + f64(theta) * h_step
        # The pitched gap is never below the in-plane one (half chords are at most D/2): a sample
        # whose in-plane gap is positive and not below min_gap can neither touch nor lower min_gap,
        # so its two cosines and square roots are skipped, without changing any result.
        in_plane_gap = y_sample[1] - y_sample[0] - case.diameter
        if in_plane_gap > real(0.0) and in_plane_gap >= min_gap:
            theta_before = theta
            continue
        gap = contact_gap(case, t_sample, y_sample)
        if gap <= real(0.0) and y_sample[2] > y_sample[3]:
            low = theta_before
            high = theta
            for _bisection in range(CONTACT_BISECTIONS):
                middle = real(0.5) * (low + high)
                if is_colliding(case, t + f64(middle) * h_step, dense_state(y, q1, q2, q3, q4, middle)):
                    high = middle
                else:
                    low = middle
            theta_end = high
            collided = True
            break
        min_gap = wp.min(min_gap, gap)
        theta_before = theta
    return collided, theta_end, min_gap


@wp.func
def steady_increment(case: TwoDiskCase, t: wp.float64, t_end: wp.float64, theta_end: real, y: vec4r,
                     y_end: vec4r, q1: vec4r, q2: vec4r, q3: vec4r, q4: vec4r):
    """Phase 2: the steady-window integrals (``steady_integrand``) over the accepted part [t, t_end]
    of a step, by Simpson's rule on the dense output; y_end is the state at t_end (before any
    impulse). Returns their increments (a, b) [m s, m s²]."""
    span = t_end - t
    # cos ωt and sin ωt at the three Simpson points: one sin_cos at t and one of the half step's
    # angle ω span / 2, the other two by rotation, rather than a libm cos and sin at each point.
    sin_0, cos_0 = sin_cos(case.forcing.omega * t)
    sin_half, cos_half = sin_cos(case.forcing.omega * (f64(0.5) * span))
    cos_1 = cos_0 * cos_half - sin_0 * sin_half
    sin_1 = sin_0 * cos_half + cos_0 * sin_half
    cos_2 = cos_1 * cos_half - sin_1 * sin_half
    sin_2 = sin_1 * cos_half + cos_1 * sin_half
    a0, b0 = steady_integrand(case, t, y, cos_0, sin_0)
    a1, b1 = steady_integrand(case, t + f64(0.5) * span, dense_state(y, q1, q2, q3, q4, real(0.5) * theta_end),
                              cos_1, sin_1)
    a2, b2 = steady_integrand(case, t_end, y_end, cos_2, sin_2)
    weight = real(span / f64(6.0))
    return weight * (a0 + real(4.0) * a1 + a2), weight * (b0 + real(4.0) * b1 + b2)


@wp.func
def write_samples(out: TwoDiskOutputs, slot: int, sample_index: int, interval: wp.float64, t: wp.float64,
                  t_end: wp.float64, h_step: wp.float64, y: vec4r, q1: vec4r, q2: vec4r, q3: vec4r,
                  q4: vec4r):
    """Phase 3: the trajectory samples n × interval that fall in [t, t_end], from the dense output,
    into row ``slot`` of out.trajectory. Returns the index of the next sample."""
    sample_count = out.trajectory.shape[1]
    while sample_index < sample_count:
        t_sample = f64(sample_index) * interval
        if t_sample > t_end:
            break
        out.trajectory[slot, sample_index] = wp.vec4d(dense_state(y, q1, q2, q3, q4, real((t_sample - t) / h_step)))
        sample_index += 1
    return sample_index


@wp.func
def flag_status(out: TwoDiskOutputs, i: int, bit: int):
    """Set a STATUS_* bit of case i."""
    out.status[i] = out.status[i] | bit


@wp.func
def log_contact(settings: IntegratorSettings, out: TwoDiskOutputs, i: int, t_end: wp.float64, v1: real, v2: real,
                kind: int):
    """Log a contact at t_end [s] with velocities v1, v2 [m/s] going in, in case i's outputs
    (``start_log``): Eq. 13's V_col into the statistics, the event into the event log while it has
    room, and a rafting one (kind not CONTACT_COLLISION) into raft_count."""
    v_col = real(0.5) * wp.abs(v1 - v2)
    count = out.collision_count[i]
    if count < settings.event_capacity:
        out.event_time[i, count] = t_end
        out.event_velocity_1[i, count] = f64(v1)
        out.event_velocity_2[i, count] = f64(v2)
        out.event_kind[i, count] = f64(kind)
    elif settings.event_capacity > 0:
        # Capacity 0 asks for no event log at all, so nothing overflows.
        out.events_dropped[i] = out.events_dropped[i] + 1
        flag_status(out, i, STATUS_EVENT_OVERFLOW)
    out.collision_count[i] = count + 1
    if count == 0:
        out.t_first[i] = t_end
    out.t_last[i] = t_end
    add_to_output(out.v_col_sum, i, v_col)
    raise_output(out.v_col_max, i, v_col)
    if kind != CONTACT_COLLISION:
        out.raft_count[i] = out.raft_count[i] + 1


@wp.func
def impulse_work(mass: real, restitution: real, v1: real, v2: real):
    """Kinetic energy [J] the impulse of Eq. 12 takes from two disks of mass m going in at v1, v2:
    ¼ m (1 − ε²) (v1 − v2)² (half the reduced mass times the approach speed squared, less ε²)."""
    approach = v1 - v2
    return real(0.25) * mass * (real(1.0) - restitution * restitution) * approach * approach


@wp.func
def apply_collision(case: TwoDiskCase, settings: IntegratorSettings, out: TwoDiskOutputs, i: int, t_end: wp.float64,
                    y_contact: vec4r):
    """Phase 4: the restitution impulse of Eq. 12 at a located collision, logged (``log_contact``)
    and its dissipation booked. Returns the state just after the impulse."""
    v1 = y_contact[2]
    v2 = y_contact[3]
    v1_after, v2_after = collision_velocities(v1, v2, case.forcing.mass, case.forcing.mass, case.restitution)
    log_contact(settings, out, i, t_end, v1, v2, CONTACT_COLLISION)
    add_to_output(out.collision_work, i, impulse_work(case.forcing.mass, case.restitution, v1, v2))
    return vec4r(y_contact[0], y_contact[1], v1_after, v2_after)


@wp.func
def settle_resting_contact(case: TwoDiskCase, out: TwoDiskOutputs, i: int, t_end: wp.float64, y: vec4r):
    """Phase 5, after a step without a collision that ends in contact (resting: the free flight
    let the pressed disks overlap). The impulse stops the approach, and each disk moves back by
    half the overlap (equal masses: the centre of mass stays), so that the overlap of one step
    (½ |ΔẌ| h²) never builds up over the steps of a sustained contact, booked in case i's outputs.
    Returns the state and the overlap gap [m] (negative)."""
    overlap_gap = contact_gap(case, t_end, y)
    v1_after, v2_after = collision_velocities(y[2], y[3], case.forcing.mass, case.forcing.mass, case.restitution)
    out.resting_contacts[i] = out.resting_contacts[i] + 1
    flag_status(out, i, STATUS_RESTING_CONTACT)
    add_to_output(out.collision_work, i, impulse_work(case.forcing.mass, case.restitution, y[2], y[3]))
    return vec4r(y[0] + real(0.5) * overlap_gap, y[1] - real(0.5) * overlap_gap, v1_after, v2_after), overlap_gap


@wp.func
def forcing_at_mean_gap(case: TwoDiskCase, table: wp.array2d(dtype=real), i: int):
    """``case.forcing`` with the pair forcing's coefficients at the pair's running-mean gap (row i of
    the pair table, ``pair_forcing_at``). The kernel moves the interaction there after every accepted
    step, and the next step starts from a fresh evaluation: reusing the last stage (computed with the
    old interaction) is a jump the error control resolves with ever smaller steps (1.7 times the
    steps on the paper's conditions; 4.1 times on 1 000 tiled paper cases, studies/commit_timing.py,
    2026-12-22), and holding the interaction for a fraction of a period lags the mean gap (at T/8, V_col
    4 % off the continuous reference) for no saving."""
    gap_ratio = wp.max(case.mean_gap / case.diameter, real(1e-9))
    return pair_forcing_at(case.forcing, table, i, case.pair_nodes, wp.log(gap_ratio))


@wp.func
def start_log(out: TwoDiskOutputs, i: int):
    """Zero case i's collision statistics as its integration goes: status bits (STATUS_*),
    collision_count, events_dropped past the event log's capacity, resting_contacts, the times of
    the first and last collision [s], and the sum and largest V_col [m/s] (Eq. 13); raft_count of
    the contacts that began rafting, and collision_work [J], the kinetic energy the impulses took.
    They are kept in the outputs, not in the thread: touched at contacts only, they were values held
    across every step (on a GPU, registers spilled to local memory)."""
    out.status[i] = 0
    out.collision_count[i] = 0
    out.events_dropped[i] = 0
    out.resting_contacts[i] = 0
    out.t_first[i] = f64(0.0)
    out.t_last[i] = f64(0.0)
    out.v_col_sum[i] = f64(0.0)
    out.v_col_max[i] = f64(0.0)
    out.raft_count[i] = 0
    out.collision_work[i] = f64(0.0)


@wp.func
def start_tracker(out: TwoDiskOutputs, i: int, case: TwoDiskCase, interval: wp.float64, y: vec4r):
    """A Tracker with no samples yet and case i's tracked V_col outputs zeroed, given its first
    sample at t = 0 when tracking is on."""
    tracker = Tracker()
    tracker.held = int(0)
    tracker.next_index = int(0)
    tracker.pending = int(0)
    out.tracked_count[i] = 0
    out.v_col_tracked_sum[i] = f64(0.0)
    out.v_col_tracked_max[i] = f64(0.0)
    if interval > f64(0.0):
        tracker = track(tracker, out, i, case, interval, y[0], y[1])
    return tracker


@wp.func
def start_steady_sums(out: TwoDiskOutputs, i: int):
    """Zero case i's steady-window sums (``add_steady_increment``)."""
    out.steady_duration[i] = f64(0.0)
    out.gap_integral[i] = f64(0.0)
    out.midpoint_integral[i] = f64(0.0)
    out.surge_cos_1[i] = f64(0.0)
    out.surge_sin_1[i] = f64(0.0)
    out.surge_cos_2[i] = f64(0.0)
    out.surge_sin_2[i] = f64(0.0)
    out.surge_trend_1[i] = f64(0.0)
    out.surge_trend_2[i] = f64(0.0)


@wp.func
def add_steady_increment(out: TwoDiskOutputs, i: int, span: wp.float64, a: vec4r, b: vec4r):
    """Add one step's steady-window increments (``steady_increment``: a = gap, midpoint, surge
    cos and sin of disk 1 [m s]; b = surge cos and sin of disk 2 [m s], surge trends [m s²]) and
    its span [s] to case i's sums. The sums live in the outputs, not in the thread: nine values
    held across every step were nine values the GPU's registers had no room for. Each is added in
    the working precision (``add_to_output``)."""
    out.steady_duration[i] = out.steady_duration[i] + span
    add_to_output(out.gap_integral, i, a[0])
    add_to_output(out.midpoint_integral, i, a[1])
    add_to_output(out.surge_cos_1, i, a[2])
    add_to_output(out.surge_sin_1, i, a[3])
    add_to_output(out.surge_cos_2, i, b[0])
    add_to_output(out.surge_sin_2, i, b[1])
    add_to_output(out.surge_trend_1, i, b[2])
    add_to_output(out.surge_trend_2, i, b[3])


@wp.func
def write_outputs(out: TwoDiskOutputs, i: int, steps_accepted: int, steps_rejected: int, min_gap: real):
    """Write case i's results that the thread held, once, at the end of its integration (the
    collision statistics, the steady-window sums, the tracked V_col and the rafting and overwash
    outputs are there already: ``start_log``, ``add_steady_increment``, ``start_tracker``,
    ``start_raft_outputs``)."""
    out.steps_accepted[i] = steps_accepted
    out.steps_rejected[i] = steps_rejected
    out.min_gap[i] = f64(min_gap)


def _integrate_kernel(barriers: bool, slope: bool, name: str):
    """The two-disk kernel, built for what its cases can take, chosen at build time with
    ``wp.static``. ``barriers``: every case has edge barriers and no overwash damping, so the build
    leaves out rafting (its contact search, kind, friction and books) and the overwash-damped
    right-hand side, and steps ``plain_rhs``. ``slope``: every case is also under the slope forcing,
    so it leaves out the potential and pair forcings' running means and re-evaluation too, and steps
    ``slope_rhs``. Each build has the whole one's physics on the cases it is for (``kernel_for``
    picks it); on a CPU, which fuses multiply-adds differently in each build, the results agree
    to rounding, not bit for bit (tests/test_kernel_boundary.py)."""
    # The right-hand side a barrier build steps and its steppers, fixed at build time (the whole
    # build picks two_disk_rhs or plain_rhs per case at run time).
    barrier_rhs = slope_rhs if slope else plain_rhs
    barrier_dopri5_step, barrier_rk4_step = ((slope_dopri5_step, slope_rk4_step) if slope
                                             else (plain_dopri5_step, plain_rk4_step))

    def integrate_two_disk(cases: TwoDiskCases, settings: IntegratorSettings, out: TwoDiskOutputs):
        """Integrate every case of ``cases`` over [0, duration]; launch with dim = case_count.

        Each accepted step: locate the first contact on the dense output (``locate_contact``); a
        contact slower than resting_speed is resting, handled at the step's end; accumulate the
        steady window (``steady_increment``); write trajectory and tracker samples
        (``write_samples``, ``track_step``); apply the collision (``apply_collision``) or settle a
        resting contact (``settle_resting_contact``); choose the next step."""
        i = wp.tid()
        case = load_case(cases, i)

        t = f64(0.0)
        y = vec4r(case.rest_position_1, case.rest_position_2, case.initial_velocity_1, case.initial_velocity_2)
        dydt = two_disk_rhs(case, t, y)
        h = case.initial_step
        if settings.method == METHOD_RK4:
            h = settings.fixed_step
        last_accepted = bool(True)

        start_log(out, i)
        start_raft_outputs(out, i)
        clock_index = int(0)
        steps_accepted = int(0)
        steps_rejected = int(0)
        min_gap = contact_gap(case, t, y)
        if case.raft_state != CONTACT_COLLISION:
            out.max_overlap[i] = f64(-min_gap)
            min_gap = real(0.0)
        start_steady_sums(out, i)

        slot = out.trajectory_slot[i]
        sample_index = int(0)
        if slot >= 0:
            out.trajectory[slot, 0] = wp.vec4d(y)
            sample_index = 1
        tracker = start_tracker(out, i, case, settings.tracking_interval, y)

        while t < case.duration:
            if steps_accepted + steps_rejected >= settings.max_steps:
                flag_status(out, i, STATUS_MAX_STEPS)
                break
            stop = next_stop(case, t)
            h_step = wp.min(h, stop - t)
            lands_on_stop = h >= stop - t

            error_norm = real(0.0)
            if wp.static(barriers):
                if settings.method == METHOD_RK4:
                    y_new, dydt_new, error, q1, q2, q3, q4 = wp.static(barrier_rk4_step)(case, t, y, dydt, h_step)
                else:
                    y_new, dydt_new, error, q1, q2, q3, q4 = wp.static(barrier_dopri5_step)(case, t, y, dydt, h_step)
                    error_norm = scaled_error_norm(error, y, y_new, settings.atol, settings.rtol)
            else:
                full = needs_full_rhs(case)
                if settings.method == METHOD_RK4:
                    if full:
                        y_new, dydt_new, error, q1, q2, q3, q4 = two_disk_rk4_step(case, t, y, dydt, h_step)
                    else:
                        y_new, dydt_new, error, q1, q2, q3, q4 = plain_rk4_step(case, t, y, dydt, h_step)
                else:
                    if full:
                        y_new, dydt_new, error, q1, q2, q3, q4 = two_disk_dopri5_step(case, t, y, dydt, h_step)
                    else:
                        y_new, dydt_new, error, q1, q2, q3, q4 = plain_dopri5_step(case, t, y, dydt, h_step)
                    error_norm = scaled_error_norm(error, y, y_new, settings.atol, settings.rtol)

            if error_norm > real(1.0):
                steps_rejected += 1
                h = h_step * step_size_factor(error_norm, False)
                last_accepted = False
                if h < f64(1.0e-12) * wp.max(f64(1.0), t):
                    flag_status(out, i, STATUS_STEP_UNDERFLOW)
                    break
                continue
            steps_accepted += 1
            if not wp.isfinite(y_new[0] + y_new[1] + y_new[2] + y_new[3]):
                flag_status(out, i, STATUS_NONFINITE)
                break

            collided = bool(False)
            raft_ends = bool(False)
            theta_end = real(1.0)
            if wp.static(barriers):
                collided, theta_end, min_gap = locate_contact(case, t, h_step, y, q1, q2, q3, q4, min_gap)
            else:
                if case.raft_state == CONTACT_COLLISION:
                    collided, theta_end, min_gap = locate_contact(case, t, h_step, y, q1, q2, q3, q4, min_gap)
                else:
                    raft_ends, theta_end, max_overlap = locate_raft_end(case, t, h_step, y, q1, q2, q3, q4,
                                                                        real(out.max_overlap[i]))
                    out.max_overlap[i] = f64(max_overlap)
                    if max_overlap >= case.diameter:
                        # The rider has passed wholly over the other disk: beyond this model (two disks in a line).
                        flag_status(out, i, STATUS_RAFT_OVERRUN)
                        break
            y_contact = dense_state(y, q1, q2, q3, q4, theta_end)
            kind = CONTACT_COLLISION
            if wp.static(not barriers):  # with edge barriers every contact is a collision
                if collided:
                    kind = classify_contact(case, t + f64(theta_end) * h_step, y_contact)
            if collided and kind == CONTACT_COLLISION and real(0.5) * (y_contact[2] - y_contact[3]) < settings.resting_speed:
                # A contact too slow to be a collision: keep the whole step and apply the impulse
                # at its end, so that sustained contact cannot stall the integration.
                collided = False
                theta_end = real(1.0)
            if collided:
                min_gap = wp.min(min_gap, contact_gap(case, t + f64(theta_end) * h_step, y_contact))
            t_end = t + f64(theta_end) * h_step
            if lands_on_stop and not collided and not raft_ends:
                t_end = stop
            y_end = y_new
            if collided or raft_ends:
                y_end = y_contact

            if wp.static(not barriers):
                if case.raft_state != CONTACT_COLLISION:
                    add_to_output(out.friction_work, i, raft_increment(case, t, t_end, theta_end, y, y_end, q1, q2, q3, q4))
                    if t >= case.steady_start:
                        add_to_output(out.raft_time, i, real(t_end - t))
            if t_end >= case.steady_start and case.overwash_interval > f64(0.0):
                clock_index = overwash_step(out, i, clock_index, case, t, t_end, h_step, y, q1, q2, q3, q4)

            if t >= case.steady_start:
                da, db = steady_increment(case, t, t_end, theta_end, y, y_end, q1, q2, q3, q4)
                add_steady_increment(out, i, t_end - t, da, db)

            if slot >= 0:
                sample_index = write_samples(out, slot, sample_index, settings.sample_interval, t, t_end, h_step, y,
                                             q1, q2, q3, q4)
            tracker = track_step(tracker, out, i, case, settings.tracking_interval, t, t_end, h_step, y, q1, q2, q3, q4)
            if collided and settings.tracking_interval > f64(0.0) and tracker.held > 0 and tracker.pending == 0:
                tracker.pending = 1

            if wp.static(not slope):
                if case.forcing.forcing_model != FORCING_SLOPE:
                    # The running means the radiation damping is measured from, once per accepted step,
                    # fed the step's mean velocity (an exponential mean, exact for a velocity constant
                    # over the step); inside the next step two_disk_rhs moves them on from here.
                    end_1 = y_end[0]
                    end_2 = y_end[1]
                    span = t_end - t
                    weight = mean_velocity_weight(span, case.forcing.radiation_memory)
                    case.mean_velocity_1 += weight * ((end_1 - y[0]) / real(span) - case.mean_velocity_1)
                    case.mean_velocity_2 += weight * ((end_2 - y[1]) / real(span) - case.mean_velocity_2)
                    case.mean_time = t_end
                    if case.pair_nodes > 0:
                        # The pair forcing follows the pair's running-mean gap (the same memory τ, fed
                        # the step's mean gap between its ends): the interaction of the gap the floes
                        # hold over a few periods, not of the gap's oscillation within one (applied
                        # below).
                        step_gap = real(0.5) * ((end_2 - end_1) + (y[1] - y[0])) - case.diameter
                        case.mean_gap += weight * (step_gap - case.mean_gap)

            if wp.static(barriers):
                restart = bool(False)
                if collided:
                    y = apply_collision(case, settings, out, i, t_end, y_contact)
                    restart = True
                else:
                    y = y_new
                    dydt = dydt_new
                    if is_colliding(case, t_end, y):
                        y, overlap_gap = settle_resting_contact(case, out, i, t_end, y)
                        min_gap = wp.min(min_gap, overlap_gap)
                        restart = True
                if wp.static(not slope):
                    restart = restart or case.pair_nodes > 0
                    if case.pair_nodes > 0:
                        case.forcing = forcing_at_mean_gap(case, cases.pair_table, i)
                if restart:
                    dydt = wp.static(barrier_rhs)(case, t_end, y)
            else:
                if collided and kind != CONTACT_COLLISION:
                    # Rafting: the edges pass one above the other, no impulse; the pair is rafted from here.
                    log_contact(settings, out, i, t_end, y_contact[2], y_contact[3], kind)
                    case.raft_state = kind
                    y = y_contact
                    dydt = two_disk_rhs(case, t_end, y)
                elif collided:
                    y = apply_collision(case, settings, out, i, t_end, y_contact)
                    dydt = two_disk_rhs(case, t_end, y)
                elif raft_ends:
                    case.raft_state = CONTACT_COLLISION
                    y = y_contact
                    dydt = two_disk_rhs(case, t_end, y)
                else:
                    y = y_new
                    dydt = dydt_new
                    if case.raft_state == CONTACT_COLLISION and is_colliding(case, t_end, y):
                        kind = classify_contact(case, t_end, y)
                        if kind != CONTACT_COLLISION:
                            log_contact(settings, out, i, t_end, y[2], y[3], kind)
                            case.raft_state = kind
                        else:
                            y, overlap_gap = settle_resting_contact(case, out, i, t_end, y)
                            min_gap = wp.min(min_gap, overlap_gap)
                        dydt = two_disk_rhs(case, t_end, y)

                if case.pair_nodes > 0:
                    case.forcing = forcing_at_mean_gap(case, cases.pair_table, i)
                    dydt = two_disk_rhs(case, t_end, y)

            if settings.method == METHOD_RK4:
                h = settings.fixed_step
            else:
                h = wp.min(case.max_step, h_step * step_size_factor(error_norm, last_accepted))
            last_accepted = True
            t = t_end

        write_outputs(out, i, steps_accepted, steps_rejected, min_gap)

    return wp.kernel(integrate_two_disk, name=name)


#: The kernel of every case; its build for cases with edge barriers and no overwash damping under
#: any forcing (``barrier_cases``: no rafting); and its lean build for those under the slope forcing
#: (``lean_cases``: no other forcing's terms either). Each has the whole kernel's physics on its
#: cases, without the branches they never take (on a CPU the same results to rounding).
integrate_two_disk = _integrate_kernel(barriers=False, slope=False, name="integrate_two_disk")
integrate_two_disk_barriers = _integrate_kernel(barriers=True, slope=False, name="integrate_two_disk_barriers")
integrate_two_disk_lean = _integrate_kernel(barriers=True, slope=True, name="integrate_two_disk_lean")


#: The builds of the two-disk kernel by number (``case_builds``), the most general first.
BUILD_WHOLE, BUILD_BARRIERS, BUILD_LEAN = 0, 1, 2


def case_builds(packed: dict) -> np.ndarray:
    """The leanest build each case of the packed table (``pack_cases``) can run, shape (cases,):
    BUILD_LEAN under the slope forcing with edge barriers and no overwash damping, BUILD_BARRIERS
    with edge barriers and no overwash damping under another forcing (no contact can raft, no wave
    force is cut; the overwash clock is kept), else BUILD_WHOLE."""
    barriers = (packed["edge_barrier"] != 0.0) & (packed["overwash_damping"] == 0.0)
    return np.where(barriers, np.where(packed["forcing_model"] == 0.0, BUILD_LEAN, BUILD_BARRIERS), BUILD_WHOLE)


def _shard_builds(packed: dict, rows) -> np.ndarray:
    return case_builds({name: packed[name][rows] for name in ("edge_barrier", "overwash_damping", "forcing_model")})


def barrier_cases(packed: dict, rows) -> bool:
    """Whether every case ``rows`` (a slice or an integer array) of the packed table can run the
    barrier build (``case_builds``)."""
    return bool(np.all(_shard_builds(packed, rows) >= BUILD_BARRIERS))


def lean_cases(packed: dict, rows) -> bool:
    """Whether every case ``rows`` (a slice or an integer array) of the packed table can run the
    lean build (``case_builds``)."""
    return bool(np.all(_shard_builds(packed, rows) == BUILD_LEAN))


def kernel_for(packed: dict, rows):
    """The kernel to launch on the cases ``rows`` (a slice or an integer array) of the packed
    table, the leanest every one of them can take (``case_builds``): ``integrate_two_disk_lean``,
    ``integrate_two_disk_barriers`` or ``integrate_two_disk``."""
    build = int(_shard_builds(packed, rows).min(initial=BUILD_LEAN))
    return {BUILD_LEAN: integrate_two_disk_lean, BUILD_BARRIERS: integrate_two_disk_barriers}.get(build, integrate_two_disk)
