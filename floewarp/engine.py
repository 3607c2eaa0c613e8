"""simulate(): cases table → packed device arrays → the two-disk kernel → pandas tables.

``simulate`` reads as its phases: check the cases and options (``check_cases``), choose the
traced cases (``_trajectory_slots``), pack the cases into the kernel's arrays
(``two_disk.pack_cases``), launch the kernel shard by shard (``_launch``), and build the tables,
each shard's as it comes back (``_ResultAssembly``). The options are one ``SimulateOptions`` record (``floewarp.options``).
"""

from __future__ import annotations

import math
import os
import time
import warnings
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from .cases import INPUT_COLUMNS, forcing_rows, interaction_gap, validate_cases, wave_quantities
from .device import load_kernels, resolve_device, warp
from .hydrodynamics import RADIATION_MEMORY_PERIODS, disk_draft, disk_hydrodynamics, excitation_sin_cos, mean_drift_force
from .pair_hydrodynamics import eq15_forces, pair_hydrodynamics, shipped_pair_table
from .kernels import two_disk
from .kernels.float32 import two_disk as float32_two_disk
from .kernels.sliding import FORCING_PAIR, FORCING_POTENTIAL, PAIR_SLOTS_NAMES
from .measures import REGIME_NAMES, collision_frequency, regime_code, relative_surge, surge_rao
from .options import OptionRange, SimulateOptions
from .schema import DERIVED_COLUMNS, EVENT_COLUMNS, SUMMARY_OUTPUT_COLUMNS, TRAJECTORY_COLUMNS
from .status import FAILED_WORDS, join_words
from .tables import write_table
from .validity import pair_interaction_carried, physics_domain, surface_follower_edge_water, water_can_reach_edge

#: The events table's ``kind`` of an event the kernel logs as 0 (a collision) and as anything else
#: (the rafted state it began). The tables' words are taken from small pandas indexes by their
#: codes: pandas' own string type either way (object in pandas 2, Arrow-backed ``str`` in pandas 3),
#: without a Python string per row for pandas to convert (in pandas 3 that took 0.4 s of the
#: tables of 10⁶ cases on the H100's host).
EVENT_KINDS = pd.Index(["collision", "rafting"])
REGIMES = pd.Index(REGIME_NAMES)

#: The kernel's status bits (``floewarp.kernels.two_disk``) and the status word of each.
STATUS_BITS = {
    int(two_disk.STATUS_NONFINITE): "nonfinite",
    int(two_disk.STATUS_EVENT_OVERFLOW): "event_overflow",
    int(two_disk.STATUS_MAX_STEPS): "max_steps",
    int(two_disk.STATUS_STEP_UNDERFLOW): "step_underflow",
    int(two_disk.STATUS_RESTING_CONTACT): "resting_contact",
    int(two_disk.STATUS_RAFT_OVERRUN): "raft_overrun",
}
#: The bits after which a case's numbers are not trustworthy and are returned as NaN.
FAILED_BITS = sum(bit for bit, word in STATUS_BITS.items() if word in FAILED_WORDS)


@dataclass
class SimulationResult:
    """What ``simulate`` returns.

    summary: one row per case, indexed like the cases table: every input column (completed
    with defaults), derived ``wavenumber`` [1/m], ``frequency`` [Hz], ``wavelength`` [m],
    ``a_over_s0``, ``wavelength_over_D``, and the outputs of ``SUMMARY_OUTPUT_COLUMNS``.
    events: one row per logged collision, columns of ``EVENT_COLUMNS``.
    trajectories: one row per sample of the selected cases: case, t [s], X1, X2 [m],
    V1, V2 [m/s]; empty unless requested.
    settings: the integrator options used.
    timings: wall-clock seconds of the stages: "prepare" (checks and packing), "upload",
    "kernel" (on a GPU the kernels' own time; on the CPU until the last shard's kernel ended),
    "download" (copies back), "shard_tables" (the host building each shard's tables, on a GPU
    while the next chunk's kernel runs), "run" (the launch loop, those tables included) and
    "tables" (joining the shards' tables after the loop); "threads", the CPU threads used.
    """

    summary: pd.DataFrame
    events: pd.DataFrame
    trajectories: pd.DataFrame
    settings: dict = field(default_factory=dict)
    timings: dict = field(default_factory=dict)

    def to_files(self, directory, formats=("parquet", "csv")) -> list[Path]:
        """Write summary, events and (if any) trajectories to ``directory`` as Parquet (units and
        descriptions in the schema, the run's ``settings`` as JSON under ``floewarp_settings``:
        method, tolerances, precision, device, ...) and CSV; returns the paths."""
        schemas = (SUMMARY_OUTPUT_COLUMNS, DERIVED_COLUMNS, INPUT_COLUMNS)
        written = write_table(self.summary, directory, "summary", "summary", schemas, formats, settings=self.settings)
        written += write_table(self.events, directory, "events", "events", (EVENT_COLUMNS,), formats, index=False,
                               settings=self.settings)
        if len(self.trajectories):
            written += write_table(self.trajectories, directory, "trajectories", "trajectories", (TRAJECTORY_COLUMNS,),
                                   formats, index=False, settings=self.settings)
        return written


class LongRunWarning(UserWarning):
    """A run estimated to take long (the estimate is in the message)."""


#: Case-steps per second assumed for the work estimate: one CPU thread, and one GPU (the measured
#: rates of the Speed page's table (docs/speed.md), rounded down). A run estimated past LONG_RUN_SECONDS warns.
STEP_RATE_CPU_THREAD = 1.0e6
STEP_RATE_GPU = 5.0e8
LONG_RUN_SECONDS = 600.0
PROGRESS_AFTER_SECONDS = 10.0


def estimate_steps(complete: pd.DataFrame, period: np.ndarray, options: SimulateOptions) -> np.ndarray:
    """Fewest integrator steps each case can take [-], shape (cases,): duration / dt for RK4, and
    duration over the step cap (max_step_periods × wave period [s]) for Dormand–Prince, whose
    steps are never longer. A case whose fewest steps exceed ``max_steps`` would stop unfinished:
    it is refused here, naming it; so is an RK4 step above a quarter of the shortest period."""
    duration = complete["duration"].to_numpy()
    if options.method == "rk4":
        OptionRange(0.0, 0.25 * float(period.min()), "s (at most a quarter of the shortest wave period)").check(
            "dt", options.dt)
        steps = duration / options.dt
    else:
        steps = duration / (options.max_step_periods * period)
    over = steps > options.max_steps
    if over.any():
        labels = list(complete.index[over])
        shown = ", ".join(repr(x) for x in labels[:5]) + (f" and {len(labels) - 5} more" if len(labels) > 5 else "")
        how = "duration / dt" if options.method == "rk4" else "duration / (max_step_periods × wave period)"
        raise ValueError(f"case(s) {shown} need at least {steps[over].max():.3g} steps ({how}), more than "
                         f"max_steps = {options.max_steps}: shorten 'duration' (largest {duration[over].max():.3g} s) "
                         "or raise max_steps")
    return steps


def resolve_options(options: SimulateOptions | None, changes: dict) -> SimulateOptions:
    """The options of a call: ``options`` (default: the defaults) with the keyword ``changes``;
    ValueError naming an unknown keyword or a value out of range."""
    if options is not None and not isinstance(options, SimulateOptions):
        raise ValueError(f"options must be a floewarp.SimulateOptions, got {type(options).__name__}")
    return SimulateOptions.from_mapping(changes, options)


def check_cases(cases: pd.DataFrame, options: SimulateOptions) -> tuple[pd.DataFrame, dict, np.ndarray]:
    """The checks of a cases table before it runs: ``validate_cases`` (names, values and ranges of
    every column) and each case's step budget under ``options`` (``estimate_steps``). Returns the
    completed table, its wave quantities (``wave_quantities``) and the fewest steps per case."""
    complete = validate_cases(cases)
    waves = wave_quantities(complete)
    return complete, waves, estimate_steps(complete, 1.0 / waves["frequency"], options)


def potential_forcing(complete: pd.DataFrame, waves: dict) -> dict:
    """The potential and pair forcings' constants of the cases with ``forcing == "potential"`` or
    ``"pair"`` (``floewarp.hydrodynamics``, ``floewarp.pair_hydrodynamics``), for the kernel and the
    summary: ``rows`` (bool, shape (cases,), either forcing); ``packed``, the kernel's fields
    (two_disk.POTENTIAL_FIELDS, and c_m = A₁₁/m there), None without such cases;
    ``surge_added_mass`` A₁₁ [kg], ``surge_damping`` B₁₁ [N s/m] and ``surge_rao_linear``
    |ξ₁| tanh(kh) / a [-] of disk 1's linear response (three degrees of freedom of the moored
    disk; six of the moored pair), NaN under the slope forcing. TableRangeError names cases
    outside the tables."""
    count = len(complete)
    lone_rows, pair_rows = forcing_rows(complete, "potential", "pair")
    rows = lone_rows | pair_rows
    summary = {name: np.full(count, np.nan) for name in ("surge_added_mass", "surge_damping", "surge_rao_linear")}
    if not rows.any():
        return {"rows": rows, "pair_rows": pair_rows, "packed": None, **summary}
    packed = {name: np.zeros(count) for name in two_disk.POTENTIAL_FIELDS}
    packed["c_m"] = complete["c_m"].to_numpy(dtype=np.float64).copy()
    if lone_rows.any():
        _pack_lone_disk(complete, waves, lone_rows, packed, summary)
    if pair_rows.any():
        _pack_pair(complete, waves, pair_rows, packed, summary)
    packed["radiation_memory"][rows] = RADIATION_MEMORY_PERIODS * 2 * np.pi / waves["omega"][rows]
    return {"rows": rows, "pair_rows": pair_rows, "packed": packed, **summary}


def _pack_pair(complete: pd.DataFrame, waves: dict, rows: np.ndarray, packed: dict, summary: dict) -> None:
    """The pair forcing's kernel fields and summary of the ``rows``, in place: the pair's
    interaction (``floewarp.pair_hydrodynamics``) at ``interaction_gap`` to start with, and, where
    ``pair_gap`` is NaN (the default), a row of ``pair_table`` per case with the coefficients at
    every gap node of the pair table, through which the kernel follows the running-mean gap. The
    pose for rafting and overwash comes from the lone disk's heave and pitch RAOs."""
    chosen = complete.loc[rows]
    start = _pair_coefficients(chosen, waves, rows, interaction_gap(chosen) / chosen["diameter"].to_numpy())
    packed["forcing_model"][rows] = float(FORCING_PAIR)
    for name in PAIR_SLOTS_NAMES[:10]:
        packed[name][rows] = start[name]
    packed["c_m"][rows] = start["c_m"]
    lone = start["pair"]["lone"]
    packed["heave_sin"][rows], packed["heave_cos"][rows] = excitation_sin_cos(lone["heave_rao"])
    packed["pitch_sin"][rows], packed["pitch_cos"][rows] = excitation_sin_cos(lone["pitch_rao"])
    follows = np.isnan(chosen["pair_gap"].to_numpy(dtype=np.float64))
    if follows.any():
        nodes = shipped_pair_table().gap
        table = np.zeros((len(complete), nodes.size * (1 + len(PAIR_SLOTS_NAMES))))
        table[:, :nodes.size] = np.log(nodes)
        for n, gap in enumerate(nodes):
            # The same normaliser m + A11 as the start (c_m): the coupling G carries the rest.
            at = _pair_coefficients(chosen, waves, rows, np.full(len(chosen), gap), c_m=start["c_m"])
            first = nodes.size + n * len(PAIR_SLOTS_NAMES)
            for slot, name in enumerate(PAIR_SLOTS_NAMES):
                table[np.flatnonzero(rows), first + slot] = at[name]
        table[np.flatnonzero(rows)[~follows], :] = 0.0
        packed["pair_table"] = table
        packed["pair_nodes"][np.flatnonzero(rows)[follows]] = float(nodes.size)
    summary["pair_follows"] = np.zeros(len(complete), dtype=bool)
    summary["pair_follows"][np.flatnonzero(rows)[follows]] = True
    pair = start["pair"]
    summary["surge_added_mass"][rows] = pair["surge_added_mass"][:, 0, 0]
    summary["surge_damping"][rows] = pair["surge_damping"][:, 0, 0]
    summary["surge_rao_linear"][rows] = surge_rao(np.abs(pair["response"][:, 0]), 1.0, waves["wavenumber"][rows],
                                                  chosen["depth"].to_numpy())


def _pair_coefficients(chosen: pd.DataFrame, waves: dict, rows: np.ndarray, gap_over_diameter: np.ndarray,
                       c_m: np.ndarray | None = None) -> dict:
    """The kernel's pair-forcing coefficients (PAIR_SLOTS_NAMES, and c_m) of the cases ``chosen``
    (the ``rows`` of the table) at the gaps s/D given: each disk's folded excitation, the 2 × 2 surge
    damping, the coupling G = (m + A₁₁)(M + A)⁻¹ with m + A₁₁ = m (1 + c_m) (the pair's own A₁₁
    unless ``c_m`` is given), and Eq. 15's M_s, M_d from the two drifts; ``pair`` the full dict of
    ``pair_hydrodynamics``."""
    mass = chosen["mass"].to_numpy()
    pair = pair_hydrodynamics(waves["wavenumber"][rows], waves["omega"][rows], chosen["depth"], chosen["diameter"],
                              mass, chosen["thickness"], chosen["water_density"], chosen["gravity"],
                              gap_over_diameter, chosen["K"], chosen["C"], labels=chosen.index)
    out = {"pair": pair}
    excitation = pair["folded_surge_excitation"]
    out["excitation_sin"], out["excitation_cos"] = excitation_sin_cos(excitation[:, 0])
    out["excitation_sin_2"], out["excitation_cos_2"] = excitation_sin_cos(excitation[:, 1])
    damping, added = pair["surge_damping"], pair["surge_added_mass"]
    out["surge_damping"], out["surge_damping_2"] = damping[:, 0, 0], damping[:, 1, 1]
    # B₁₂ = B₂₁ and A₁₂ = A₂₁ (reciprocity); the BEM's pair differs in round-off: their mean.
    out["surge_damping_cross"] = 0.5 * (damping[:, 0, 1] + damping[:, 1, 0])
    cross = 0.5 * (added[:, 0, 1] + added[:, 1, 0])
    out["c_m"] = added[:, 0, 0] / mass if c_m is None else c_m
    normaliser = mass * (1.0 + out["c_m"])
    inertia_1, inertia_2 = mass + added[:, 0, 0], mass + added[:, 1, 1]
    determinant = inertia_1 * inertia_2 - cross**2
    out["surge_coupling_11"] = normaliser * inertia_2 / determinant
    out["surge_coupling_12"] = -normaliser * cross / determinant
    out["surge_coupling_22"] = normaliser * inertia_1 / determinant
    out["M_s"], out["M_d"] = eq15_forces(mean_drift_force(chosen["amplitude"].to_numpy()[:, None],
                                                          pair["drift_coefficient"]))
    return out


def _drifts_at_mean_gap(complete: pd.DataFrame, waves: dict, follows: np.ndarray, separation: np.ndarray,
                        derived: dict) -> None:
    """drift_force_1, drift_force_2 [N] of the pair cases that followed their mean gap, in place:
    the pair's drifts at the steady window's mean separation (at the start's gap where there is
    no window, or the run failed)."""
    chosen = complete.loc[follows]
    gap = separation[follows]
    gap = np.where(np.isfinite(gap), np.maximum(gap, 0.0), interaction_gap(chosen))
    at = _pair_coefficients(chosen, waves, follows, gap / chosen["diameter"].to_numpy())
    derived["drift_force_1"][follows] = at["M_d"] - at["M_s"]
    derived["drift_force_2"][follows] = at["M_d"] + at["M_s"]


def _pack_lone_disk(complete: pd.DataFrame, waves: dict, rows: np.ndarray, packed: dict, summary: dict) -> None:
    """The potential forcing's kernel fields and summary of the ``rows``, in place."""
    chosen = complete.loc[rows]
    hydro = disk_hydrodynamics(waves["wavenumber"][rows], waves["omega"][rows], chosen["depth"], chosen["diameter"],
                               chosen["mass"], chosen["thickness"], chosen["water_density"], chosen["gravity"],
                               chosen["K"], chosen["C"], labels=chosen.index)
    excitation_sin, excitation_cos = excitation_sin_cos(hydro["folded_surge_excitation"])
    packed["forcing_model"][rows] = float(FORCING_POTENTIAL)
    packed["surge_damping"][rows] = hydro["surge_damping"]
    packed["excitation_sin"][rows] = excitation_sin
    packed["excitation_cos"][rows] = excitation_cos
    packed["c_m"][rows] = hydro["surge_added_mass"] / chosen["mass"].to_numpy()
    # The heave and pitch the rafting and overwash tests pose the disks with (kernels.rafting).
    packed["heave_sin"][rows], packed["heave_cos"][rows] = excitation_sin_cos(hydro["heave_rao"])
    packed["pitch_sin"][rows], packed["pitch_cos"][rows] = excitation_sin_cos(hydro["pitch_rao"])
    summary["surge_added_mass"][rows] = hydro["surge_added_mass"]
    summary["surge_damping"][rows] = hydro["surge_damping"]
    summary["surge_rao_linear"][rows] = surge_rao(np.abs(hydro["surge_rao"]), 1.0, waves["wavenumber"][rows],
                                                  chosen["depth"].to_numpy())


def overwash_possible(complete: pd.DataFrame, waves: dict, potential: dict) -> np.ndarray:
    """Whether water can rise over an edge of the case's disks at all (``kernels.rafting``): the
    water at an edge over the disk's plane there is at most â (1 + |H|) + tan Θ_max D/2, with the
    heave |ζ| ≤ â |H| and tilt tan Θ_max of the disk's pose (slope forcing: H = 1, tan Θ_max = â k;
    potential: its RAOs, tan(min(â |P|, 1.5))), against the lowest freeboard a disk can have, T − 2d
    (beneath a rider), plus the barrier's height; under the slope forcing, whose pose follows the
    surface, also at most â k² D²/8 (``validity.surface_follower_edge_water``). False where a bound
    stays below it: the kernel then skips the overwash clock, whose fraction is 0 without sampling."""
    amplitude = complete["amplitude"].to_numpy(dtype=np.float64)
    diameter = complete["diameter"].to_numpy(dtype=np.float64)
    heave = np.ones(len(complete))  # |ζ| per unit amplitude
    tilt = amplitude * waves["wavenumber"]
    packed = potential["packed"]
    if packed is not None:
        rows = potential["rows"]
        heave[rows] = np.hypot(packed["heave_sin"], packed["heave_cos"])[rows]
        tilt[rows] = np.tan(np.minimum(amplitude * np.hypot(packed["pitch_sin"], packed["pitch_cos"]), 1.5))[rows]
    draft = disk_draft(complete["mass"].to_numpy(), diameter, complete["water_density"].to_numpy())
    lowest = complete["thickness"].to_numpy() - 2 * draft + np.where(
        complete["edge_barrier"].to_numpy(dtype=bool), complete["barrier_height"].to_numpy(), 0.0)
    possible = water_can_reach_edge(amplitude, amplitude * heave, tilt, diameter, lowest)
    # Under the slope forcing the disk's pose follows the surface: only the surface's curvature over
    # a half diameter lifts water over an edge (validity.surface_follower_edge_water).
    follows_surface = ~np.asarray(potential["rows"], dtype=bool)
    possible[follows_surface] &= (surface_follower_edge_water(amplitude, waves["wavenumber"], diameter)
                                  > lowest)[follows_surface]
    return possible


def _check_threads(threads) -> None:
    if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1):
        raise ValueError(f"option 'threads' = {threads!r} must be a positive integer")


LAUNCH_ORDERS = ("cost", "table")
"""The orders ``simulate`` can launch the cases in (its ``launch_order``)."""


def _check_launch_order(launch_order) -> None:
    if launch_order not in LAUNCH_ORDERS:
        raise ValueError(f"option 'launch_order' = {launch_order!r} unknown; allowed {list(LAUNCH_ORDERS)}")


def cost_order(packed: dict) -> np.ndarray | None:
    """The order ``simulate`` launches the packed cases (``two_disk.pack_cases``) in, shape
    (cases,) (a permutation; None where it is the table's own): grouped by kernel build
    (``two_disk.case_builds``, the most general first, so that each shard runs the leanest build
    it can), then by expected cost, the largest first: the fewest steps a case can take, duration
    over its step cap [-], and, among equals, its wave steepness a k [-] (the error control takes
    more of the steps in steeper waves). A GPU runs a warp of 32 threads until its slowest case
    ends: on the paper's 22 conditions tiled, 58 % of its thread-steps are useful in the table's
    order and 99 % in this one. A CPU's threads take the costly shards first and end together."""
    builds = two_disk.case_builds(packed)
    fewest_steps = packed["duration"] / packed["max_step"]
    steepness = packed["amplitude"] * packed["wavenumber"]
    order = np.lexsort((-steepness, -fewest_steps, builds))
    return None if np.array_equal(order, np.arange(len(order))) else order


def _warn_long_run(steps, device, threads) -> float:
    """Warn (LongRunWarning) when the estimated kernel time passes LONG_RUN_SECONDS; returns it [s]."""
    rate = STEP_RATE_GPU if device.is_cuda else STEP_RATE_CPU_THREAD * min(threads, max(len(steps), 1))
    seconds = float(np.sum(steps)) / rate
    if seconds > LONG_RUN_SECONDS:
        warnings.warn(f"this run needs at least {np.sum(steps):.3g} integrator steps: about {seconds / 60:.0f} min on "
                      f"{device} at {rate:.2g} steps/s (a rough estimate); Ctrl-C stops it", LongRunWarning, stacklevel=3)
    return seconds


def pack_for_kernel(complete: pd.DataFrame, waves: dict, potential: dict, options: SimulateOptions):
    """The kernel's packed cases (``two_disk.pack_cases``) of a completed cases table, as ``simulate``
    launches them: each case's steady window (``steady_window_start``), the step cap, the potential
    and pair forcings' fields (``potential_forcing``) and the overwash clock only where water can
    reach an edge (``overwash_possible``). Returns (packed, steady_start [s], shape (cases,)); the
    studies that launch the kernel themselves pack through it too."""
    period = 1.0 / waves["frequency"]
    steady_start = steady_window_start(complete["duration"].to_numpy(), complete["t_s"].to_numpy(), period,
                                       options.steady_window)
    packed = two_disk.pack_cases(complete, waves["wavenumber"], waves["omega"], waves["coth_kh"], steady_start, period,
                                 options.max_step_periods, potential["packed"],
                                 overwash_clock=overwash_possible(complete, waves, potential))
    return packed, steady_start


def steady_window_start(duration, t_s, period, steady_window):
    """Start [s] of a window of whole wave periods ending at ``duration``, after the transient,
    at most ``steady_window`` long; ``duration`` (an empty window) where not one period fits."""
    longest = np.minimum(steady_window, duration - np.maximum(t_s, 0.0))
    periods = np.floor(np.maximum(longest, 0.0) / period * (1 + 1e-12))
    return np.where(periods >= 1, duration - periods * period, duration)


def simulate(cases: pd.DataFrame, device: str = "cpu", options: SimulateOptions | None = None, *,
             trajectories=None, threads: int | None = None, progress: bool | None = None,
             launch_order: str = "cost", **changes) -> SimulationResult:
    """Integrate every two-disk experiment of ``cases`` in parallel on ``device``.

    cases: DataFrame, one row per experiment, columns of ``floewarp.INPUT_COLUMNS`` (all
    optional, SI units) and any ``paper_...`` columns to carry through.
    device: "cpu", "cuda" or "cuda:N"; the same kernel runs on each.
    options: how to integrate and what to record (``floewarp.SimulateOptions``: method, rtol,
    atol, dt, max_step_periods, max_steps, event_capacity, resting_speed, steady_window,
    sample_rate, tracking_rate, with their units and defaults); ``changes``, any of those as
    keywords, change them for this call (``simulate(cases, rtol=1e-9)``).
    trajectories: None, True (every case) or a list of case labels to sample at ``sample_rate``.
    threads: CPU threads to shard the cases over (default: every core); ignored on CUDA.
    progress: show a progress bar (tqdm, on stderr) counting finished cases; None (default) shows
    one when the run is estimated to take more than PROGRESS_AFTER_SECONDS (10 s).
    launch_order: "cost" (default) launches the cases grouped by kernel build and in order of
    their expected cost (``cost_order``), so that a GPU warp's threads take as many steps as each
    other and the CPU's threads end together; "table" launches them in the table's order. The
    tables come back in the table's order either way; a case gives the same bits where it runs the
    same build, and agrees to rounding where the cost order gives it a leaner one (docs/speed.md).

    Float64 by default: the accuracy contract (0.1 mm, 2 ms against a float64 reference) sits
    below float32's round-off. ``precision="float32"`` (with rtol ≥ 1e-6 and atol ≥ 1e-8, or
    ``options=SimulateOptions.float32()``) runs the float32 build of the same kernel
    (``floewarp.kernels.float32``), time and the wave's phase still float64; it agrees with float64
    in distribution (regimes, collision counts, f_col and V_col: docs/speed.md, "float32"), not
    case by case. The tables are float64 either way.
    """
    started = time.perf_counter()
    options = resolve_options(options, changes)
    complete, waves, estimated_steps = check_cases(cases, options)
    _check_threads(threads)
    _check_launch_order(launch_order)
    potential = potential_forcing(complete, waves)
    device = resolve_device(device)
    if threads is None:
        threads = os.cpu_count() or 1
    estimated_seconds = _warn_long_run(estimated_steps, device, threads)
    slot_of, slots, sample_count = _trajectory_slots(complete, trajectories, options.sample_rate)

    packed, steady_start = pack_for_kernel(complete, waves, potential, options)
    timings = {}
    if progress is None:
        progress = estimated_seconds > PROGRESS_AFTER_SECONDS
    order = cost_order(packed) if launch_order == "cost" else None
    # On a GPU run the host's cores gather the uploads and build the tables (numpy releases the
    # GIL in its loops); on the CPU they run the kernel, and one thread builds the tables.
    host_cores = os.cpu_count() or 1
    host_pool = ThreadPoolExecutor(host_cores) if device.is_cuda and host_cores > 1 else None
    try:
        assembly = _ResultAssembly(complete, waves, potential, steady_start, options.event_capacity, slots,
                                   sample_count, order, pool=host_pool)
        _launch(packed, device, options, slots, sample_count, timings, started, threads, assembly, progress, order,
                host_pool)
        tables_started = time.perf_counter()
        settings = dict(method=options.method, rtol=options.rtol, atol=options.atol,
                        dt=options.dt if options.method == "rk4" else None, max_step_periods=options.max_step_periods,
                        max_steps=options.max_steps, event_capacity=options.event_capacity,
                        resting_speed=options.resting_speed, steady_window=options.steady_window, device=str(device),
                        sample_rate=options.sample_rate if slot_of else None, precision=options.precision)
        result = assembly.finish(1.0 / options.sample_rate, slot_of, settings)
    finally:
        if host_pool is not None:
            host_pool.shutdown(wait=True)
    timings["tables"] = time.perf_counter() - tables_started
    result.timings = timings
    return result


def _trajectory_slots(complete: pd.DataFrame, trajectories, sample_rate: float):
    """Which cases are sampled: ({label: slot}, the slot of every case (−1 untraced), shape
    (cases,), and the samples per trace); ValueError for a label that is not a case."""
    labels = complete.index
    if trajectories is None or trajectories is False:
        selected = []
    elif trajectories is True:
        selected = list(labels)
    else:
        selected = list(trajectories)
        missing = [label for label in selected if label not in complete.index]
        if missing:
            raise ValueError(f"option 'trajectories' names case(s) {missing} that are not in the cases table")
    slot_of = {label: slot for slot, label in enumerate(dict.fromkeys(selected))}
    slots = np.full(len(labels), -1, dtype=np.int32)
    if slot_of:
        slots[:] = [slot_of.get(label, -1) for label in labels]
    sample_count = int(math.floor(float(complete["duration"].max()) * sample_rate * (1 + 1e-12))) + 1 if slot_of else 1
    return slot_of, slots, sample_count


def check_simulation(cases: pd.DataFrame, device: str = "cpu", options: SimulateOptions | None = None, *,
                     trajectories=None, threads: int | None = None, launch_order: str = "cost",
                     **changes) -> pd.DataFrame:
    """Every check ``simulate(cases, device, options, trajectories=..., threads=..., launch_order=...,
    **changes)`` makes before it runs, without running: the options, the cases table, each case's
    step budget, the traced cases, the threads, the launch order and the device. Returns the
    completed cases table; ValueError names what is wrong."""
    options = resolve_options(options, changes)
    complete, waves, _ = check_cases(cases, options)
    potential_forcing(complete, waves)
    _check_threads(threads)
    _check_launch_order(launch_order)
    _trajectory_slots(complete, trajectories, options.sample_rate)
    resolve_device(device)
    return complete


CUDA_CHUNK = 1 << 18
"""Cases per launch on a GPU: chunks pipeline the next chunk's upload behind the running kernel
and bound the device memory of the event logs (event_capacity rows per case)."""


def _launch(packed, device, options: SimulateOptions, slots, sample_count, timings, started, threads, assembly,
            progress=False, order=None, host_pool=None):
    """Upload, launch, compact the event logs and copy back, shard by shard (``_shard_bounds``),
    the cases in ``order`` (``cost_order``; None: the table's), each shard's rows gathered as it is
    uploaded, and hand each shard's outputs to ``assembly`` (``_ResultAssembly.add``) as they come
    back, on the calling thread. ``host_pool`` (a GPU run's: the host's cores) gathers each chunk's
    upload (``two_disk.upload_cases``).

    On the CPU the shards run concurrently in ``threads`` threads (a Warp CPU launch runs on one
    core and releases the GIL), and the calling thread builds each shard's tables while the others
    run. On a GPU the chunks run one after another: while chunk k's kernel runs, chunk k + 1 is
    gathered into its pinned upload buffer; when chunk k's kernel ends its per-case outputs are
    copied back, its event log compacted and queued to come back (``two_disk.start_download``),
    chunk k + 1 is launched behind those copies, and the host builds chunk k's tables while it runs.
    Cases are independent, so the shards give the same bits as one launch. With ``progress`` a
    progress bar counts the cases as their shards finish.

    Stage times go to ``timings``: prepare (checks and packing), upload, kernel (on a GPU the
    integration kernels' own time, from CUDA events; on the CPU the wall time until the last
    shard's kernel ended), download (event compaction and copies back), run (the wall time of the
    whole loop, the tables built during it included) and shard_tables (the host's time building the
    shards' tables, most of it during the run)."""
    wp = warp()
    kernels = kernel_module(options.precision)
    load_kernels(kernels, device)  # before the shards' threads launch into it (Warp's loads take no lock)
    case_count = len(slots)
    event_capacity = options.event_capacity
    settings = integrator_settings(options)
    bounds = _shard_bounds(case_count, device, threads, progress)
    bar = _progress_bar(case_count, "cases", progress)
    stage = {"upload": 0.0, "kernel": 0.0, "download": 0.0, "shard_tables": 0.0, "kernel_end": 0.0}

    def shard_slots(rows):
        # Rows of the shard's own trajectory array, in launch order (the global slots follow the
        # order of the ``trajectories`` list, which need not be the table's).
        selected = slots[rows] >= 0
        local = np.full(len(selected), -1, dtype=np.int32)
        local[selected] = np.arange(int(selected.sum()), dtype=np.int32)
        return local

    def upload(start, stop, staging=None):
        begun = time.perf_counter()
        rows = _shard_rows(start, stop, order)
        cases, keep = kernels.upload_cases(packed, rows, device, staging, pool=host_pool)
        local_slots = shard_slots(rows)
        slot_array, staged_slots = kernels.stage_to_device(local_slots, wp.int32, device,
                                                           staging.trajectory_slot if staging else None)
        traced = int(np.count_nonzero(local_slots >= 0))
        out = kernels.allocate_outputs(stop - start, event_capacity, slot_array, sample_count, device,
                                       tracking=options.tracking_rate > 0, traced=traced)
        keep = (keep, staged_slots)
        stage["upload"] += time.perf_counter() - begun
        return start, stop, rows, cases, (keep, traced), out

    def launch(uploaded):
        start, stop, rows, cases, keep, out = uploaded
        events = None
        if device.is_cuda:
            events = (wp.Event(device, enable_timing=True), wp.Event(device, enable_timing=True))
            wp.get_stream(device).record_event(events[0])
        # The leanest build every case of the shard can take (fewer branches, the same physics: kernel_for).
        kernel = kernels.kernel_for(packed, rows)
        wp.launch(kernel, dim=stop - start, inputs=[cases, settings, out], device=device)
        if events is not None:
            wp.get_stream(device).record_event(events[1])
        return start, stop, out, keep, events

    def collect(launched):
        start, stop, out, _keep, events = launched  # on the CPU: copied back at once
        begun = time.perf_counter()
        raw = kernels.download_outputs(out, stop - start, event_capacity, device)
        if events is not None:
            stage["kernel"] += wp.get_event_elapsed_time(events[0], events[1]) / 1000.0
        stage["download"] += time.perf_counter() - begun
        return start, stop, raw

    def collect_start(launched):
        # A GPU chunk's outputs queued to come back through pinned buffers; collect_finish reads them.
        start, stop, out, (_keep, traced), events = launched
        begun = time.perf_counter()
        pending = kernels.start_download(out, stop - start, event_capacity, device, pinned_outputs, traced)
        stage["kernel"] += wp.get_event_elapsed_time(events[0], events[1]) / 1000.0
        stage["download"] += time.perf_counter() - begun
        return start, stop, pending

    def collect_finish(started):
        start, stop, pending = started
        begun = time.perf_counter()
        raw = kernels.finish_download(pending)
        stage["download"] += time.perf_counter() - begun
        return start, stop, raw

    def run_shard(start, stop):
        return *collect(launch(upload(start, stop))), time.perf_counter()

    def add(part, ended=None):
        begun = time.perf_counter()
        if ended is not None:
            stage["kernel_end"] = max(stage["kernel_end"], ended)
        assembly.add(*part)
        stage["shard_tables"] += time.perf_counter() - begun
        if bar is not None:
            bar.update(part[1] - part[0])

    wp.synchronize_device(device)
    launched = time.perf_counter()
    timings["prepare"] = launched - started
    pairs = list(zip(bounds[:-1], bounds[1:]))
    try:
        if device.is_cuda:
            # Two sets of pinned upload buffers, alternating: nothing pinned is allocated or freed
            # inside the loop (either would wait for the running kernel).
            # Chunk k's outputs are queued to come back (pinned buffers, asynchronous copies) before
            # chunk k + 1 is launched, and read while it runs: the GPU waits only for the copies.
            capacity = max(stop - start for start, stop in pairs)
            staging = [kernels.PinnedStaging(packed, capacity) for _ in range(min(2, len(pairs)))]
            pinned_outputs = kernels.PinnedOutputs(capacity)
            running = launch(upload(*pairs[0], staging[0]))
            assembly.derive()
            for index, pair in enumerate(pairs[1:], start=1):
                uploaded = upload(*pair, staging[index % len(staging)])  # queued behind the running kernel
                pending = collect_start(running)
                running = launch(uploaded)
                add(collect_finish(pending))
            add(collect_finish(collect_start(running)))
        elif len(pairs) == 1:
            *part, ended = run_shard(*pairs[0])
            add(part, ended)
        else:
            pool = ThreadPoolExecutor(min(threads, len(pairs)))
            try:
                # In the order they finish: the tables of one shard are built while others run.
                for future in as_completed([pool.submit(run_shard, *pair) for pair in pairs]):
                    *part, ended = future.result()
                    add(part, ended)
            except BaseException:
                pool.shutdown(wait=True, cancel_futures=True)  # Ctrl-C: finish the shards in flight only
                raise
            pool.shutdown(wait=True)
        wp.synchronize_device(device)
    finally:
        if bar is not None:
            bar.close()
    finished = time.perf_counter()
    timings["run"] = finished - launched
    timings.update({name: seconds for name, seconds in stage.items() if name not in ("kernel", "kernel_end")})
    timings["kernel"] = stage["kernel"] if device.is_cuda else stage["kernel_end"] - launched
    timings["threads"] = min(threads, len(pairs)) if device.is_cpu else 1


def kernel_module(precision: str):
    """The two-disk kernel's module of a working precision (``SimulateOptions.precision``):
    ``floewarp.kernels.two_disk``, or for "float32" the same source built in float32
    (``floewarp.kernels.float32.two_disk``, compiled on its first launch)."""
    return float32_two_disk if precision == "float32" else two_disk


def integrator_settings(options: SimulateOptions):
    """The kernel's ``IntegratorSettings`` struct from the options: the integrator by its number,
    the tolerances, the step, the step budget, the event log's rows, the resting speed, and the
    sampling and tracking intervals [s] (0: no tracker)."""
    tracking_interval = 1.0 / options.tracking_rate if options.tracking_rate > 0 else 0.0
    return kernel_module(options.precision).integrator_settings(
        options.method_code, options.rtol, options.atol, options.dt, options.max_steps, options.event_capacity,
        options.resting_speed, 1.0 / options.sample_rate, tracking_interval)


def _shard_bounds(case_count, device, threads, progress):
    """Row bounds of the shards: on the CPU several per thread (a pool of ``threads`` works
    through them, a progress bar can count them, and Ctrl-C waits only for the shards in flight);
    on a GPU chunks of CUDA_CHUNK cases, or 16 with a progress bar."""
    if device.is_cpu:
        shard_count = max(1, min(8 * threads, case_count // 16))
    else:
        shard_count = max(1, -(-case_count // CUDA_CHUNK), min(case_count, 16) if progress else 1)
    return [int(b) for b in np.linspace(0, case_count, shard_count + 1)]


def _shard_rows(start, stop, order):
    """The table rows of the shard that launches cases start..stop of ``order`` (a slice where
    the order is the table's)."""
    return slice(start, stop) if order is None else order[start:stop]


def _progress_bar(total, unit, enabled):
    """A tqdm progress bar on stderr, or None when not ``enabled``."""
    if not enabled:
        return None
    return tqdm(total=total, unit=f" {unit}", unit_scale=total >= 10_000, dynamic_ncols=True)


def _surge_fit(raw, omega, steady_start, in_window):
    """Surge amplitude [m] and phase [rad] of each disk over the steady window.

    Least-squares fit of d_j(t) = X_j − X_j(0) ≈ c0 + c1 τ + A cos ωt + B sin ωt over the window
    (whole periods, τ from its centre), from the integrals the kernel accumulates; the linear
    term keeps slow drift from leaking into the surge, as an FFT peak (Sec. II B) would let it.
    X_j − X_j(0) ≈ a cos(ωt − φ) gives a = hypot(A, B), φ = atan2(B, A).
    Returns {j: (amplitude, phase)}, NaN where the window is empty.
    """
    length = np.where(in_window, raw["steady_duration"], 1.0)
    theta0 = omega * steady_start
    # The normal equations' Gram matrix over the window is [[L, 0, 0, 0], [0, L³/12, s, c],
    # [0, s, L/2, 0], [0, c, 0, L/2]] with s = L sin θ0 / ω, c = −L cos θ0 / ω: the constant
    # decouples (the mean is not needed) and the rest is solved in closed form, per case, without
    # a batched 4 × 4 solve (a third of the tables' time for 10⁶ cases).
    half = 0.5 * length
    s = length * np.sin(theta0) / omega
    c = -length * np.cos(theta0) / omega
    pivot = length**3 / 12.0 - (s * s + c * c) / half
    surge = {}
    for j in (1, 2):
        trend_moment, cos_moment, sin_moment = raw[f"surge_trend_{j}"], raw[f"surge_cos_{j}"], raw[f"surge_sin_{j}"]
        trend = (trend_moment - (s * cos_moment + c * sin_moment) / half) / pivot
        a = (cos_moment - s * trend) / half
        b = (sin_moment - c * trend) / half
        surge[j] = (np.where(in_window, np.hypot(a, b), np.nan),
                    np.where(in_window, np.mod(np.arctan2(b, a), 2 * np.pi), np.nan))
    return surge


def _status_column(bits: np.ndarray) -> pd.Index:
    """Status words of every case from its status bits, one lookup per distinct bit pattern."""
    patterns, inverse = np.unique(bits, return_inverse=True)
    return pd.Index([_status_words(int(p)) for p in patterns]).take(inverse.ravel())


def _status_words(bits):
    return join_words(word for bit, word in STATUS_BITS.items() if bits & bit)


def _case_outputs(raw: dict, inputs: dict, event_capacity: int) -> dict:
    """The summary's output columns (``SUMMARY_OUTPUT_COLUMNS``) of the cases of one shard, from
    the kernel's per-case outputs ``raw`` (``two_disk.download_outputs``) and the cases' own
    ``inputs`` (omega [rad/s], wavenumber [1/m], depth, amplitude, s0 [m], steady_start [s], each
    shape (shard cases,)). A failed case's numbers are still here; ``_ResultAssembly.finish``
    masks them."""
    count = raw["collision_count"].astype(np.int64)
    with np.errstate(invalid="ignore", divide="ignore"):
        f_col = collision_frequency(count, raw["t_first"], raw["t_last"])
        has = count > 0
        window = raw["steady_duration"]
        in_window = window > 0
        depth, amplitude, wavenumber = inputs["depth"], inputs["amplitude"], inputs["wavenumber"]
        surge = _surge_fit(raw, inputs["omega"], inputs["steady_start"], in_window)

        def clock_share(samples):
            # No samples in a steady window: the clock was off, no water could reach an edge.
            return np.where(raw["clock_samples"] > 0, samples / np.maximum(raw["clock_samples"], 1),
                            np.where(in_window, 0.0, np.nan))
        return {
            "n_collisions": count,
            "f_col": f_col,
            "v_col_mean": np.where(has, raw["v_col_sum"] / np.maximum(count, 1), np.nan),
            "v_col_max": np.where(has, raw["v_col_max"], np.nan),
            "t_first": np.where(has, raw["t_first"], np.nan),
            "regime": regime_code(count),  # codes until _ResultAssembly._summary: REGIMES
            "separation_mean": np.where(in_window, raw["gap_integral"] / window, np.nan),
            "midpoint_drift": np.where(in_window, raw["midpoint_integral"] / window, np.nan),
            "surge_amplitude_1": surge[1][0],
            "surge_phase_1": surge[1][1],
            "surge_rao_1": surge_rao(surge[1][0], amplitude, wavenumber, depth),
            "surge_amplitude_2": surge[2][0],
            "surge_phase_2": surge[2][1],
            "surge_rao_2": surge_rao(surge[2][0], amplitude, wavenumber, depth),
            "relative_surge": relative_surge(surge[1][0], surge[1][1], surge[2][0], surge[2][1]),
            "min_gap": raw["min_gap"],
            "v_col_tracked_mean": np.where(raw["tracked_count"] > 0,
                                           raw["v_col_tracked_sum"] / np.maximum(raw["tracked_count"], 1), np.nan),
            "v_col_tracked_max": np.where(raw["tracked_count"] > 0, raw["v_col_tracked_max"], np.nan),
            "n_rafting": raw["raft_count"].astype(np.int64),
            "rafted": (raw["raft_count"] > 0) | (inputs["s0"] < 0),
            "raft_time_fraction": np.where(in_window, raw["raft_time"] / window, np.nan),
            "max_overlap": raw["max_overlap"],
            "overwash_fraction": clock_share(raw["overwash_samples"]),
            "overwash": raw["overwash_samples"] > 0,
            "overwash_fraction_1": clock_share(raw["overwash_samples_1"]),
            "overwash_fraction_2": clock_share(raw["overwash_samples_2"]),
            "collision_dissipation": raw["collision_work"],
            "friction_dissipation": raw["friction_work"],
            "steady_start": np.where(in_window, inputs["steady_start"], np.nan),
            "events_logged": np.minimum(count, event_capacity),
            "events_dropped": raw["events_dropped"].astype(np.int64),
            "resting_contacts": raw["resting_contacts"].astype(np.int64),
            "steps_accepted": raw["steps_accepted"].astype(np.int64),
            "steps_rejected": raw["steps_rejected"].astype(np.int64),
            "status": raw["status"],  # bits until _ResultAssembly._summary: _status_column
        }


#: Cases per block of ``_ResultAssembly.add`` (at least; blocks go to the host threads): enough
#: that numpy's per-call overhead stays small against its loops, few enough that a chunk of
#: 2.6 × 10⁵ cases gives each of a GPU host's cores some, and that a block's arrays (128 KB each)
#: stay in a core's cache.
BLOCK_CASES = 16384


def _raw_block(raw: dict, start: int, stop: int) -> dict:
    """Cases start..stop of one shard's outputs ``raw`` (``two_disk.download_outputs``), as views:
    the per-case arrays sliced, the events of those cases and their offsets from the block's first."""
    offsets = raw["event_offset"]
    first, last = int(offsets[start]), int(offsets[stop])
    block = {}
    for name, values in raw.items():
        if name == "event_offset":
            block[name] = offsets[start:stop + 1] - first
        elif name in two_disk.EVENT_FIELDS:
            block[name] = values[first:last]
        elif name != "trajectory":
            block[name] = values[start:stop]
    return block


def _shard_events(raw: dict, rows: np.ndarray, failed: np.ndarray) -> dict:
    """One shard's logged events as the events table's columns, in the shard's order: "row", the
    table row of each event's case; "k", its place in that case's log; t, v1, v2, v_col and
    "kind_code" (0 a collision, 1 rafting: ``EVENT_KINDS``); and "logged", the events kept per
    case, shape (shard cases,). A failed case's events are dropped (``raw``:
    ``two_disk.download_outputs``'s compacted log, case i's events at rows event_offset[i] to
    event_offset[i + 1])."""
    offsets = raw["event_offset"]
    logged = np.diff(offsets)
    k = np.arange(int(offsets[-1]), dtype=np.int64) - np.repeat(offsets[:-1], logged)
    case = np.repeat(np.arange(len(logged)), logged)
    t, v1, v2, kind = raw["event_time"], raw["event_velocity_1"], raw["event_velocity_2"], raw["event_kind"]
    if failed.any():
        kept = ~failed[case]
        case, k, t, v1, v2, kind = case[kept], k[kept], t[kept], v1[kept], v2[kept], kind[kept]
        logged = np.where(failed, 0, logged)
    return {"row": rows[case], "k": k, "t": t, "v1": v1, "v2": v2, "v_col": 0.5 * np.abs(v1 - v2),
            "kind_code": (kind != 0).astype(np.int8), "logged": logged}


class _ResultAssembly:
    """The tables of one ``simulate`` call, built shard by shard as the kernel's outputs come back
    (``add``), so that on a GPU the host builds one chunk's tables while the next chunk's kernel
    runs, and then joined (``finish``): every per-case column is written at its cases' table rows,
    so the tables come back in the table's order whatever order the cases were launched in."""

    def __init__(self, complete: pd.DataFrame, waves: dict, potential: dict, steady_start: np.ndarray,
                 event_capacity: int, slots: np.ndarray, sample_count: int, order: np.ndarray | None,
                 pool: ThreadPoolExecutor | None = None, block_cases: int | None = None):
        self.complete, self.waves, self.potential = complete, waves, potential
        # Host threads for the tables (numpy releases the GIL in its array loops): on a GPU run the
        # host's cores are otherwise idle, and its tables, not the kernel, would set the pace.
        self.pool = pool
        self.block_cases = BLOCK_CASES if block_cases is None else block_cases
        self.event_capacity, self.slots, self.order = event_capacity, slots, order
        self.inputs = {"omega": np.asarray(waves["omega"]), "wavenumber": np.asarray(waves["wavenumber"]),
                       "depth": complete["depth"].to_numpy(), "amplitude": complete["amplitude"].to_numpy(),
                       "s0": complete["s0"].to_numpy(), "steady_start": steady_start}
        count = len(complete)
        self.columns = None
        self.failed = np.zeros(count, dtype=bool)
        self.logged = np.zeros(count, dtype=np.int64)
        self.events = []
        self.trajectory = np.zeros((max(int(slots.max()) + 1, 1) if count else 1, sample_count, 4))
        self.derived = None

    def derive(self) -> None:
        """The summary's derived columns (``DERIVED_COLUMNS``): the cases' own, known before the
        kernel ends (a GPU run computes them while its first chunk runs)."""
        if self.derived is not None:
            return
        complete, waves, potential = self.complete, self.waves, self.potential
        diameter = complete["diameter"].to_numpy()
        self.derived = {
            "wavenumber": waves["wavenumber"],
            "frequency": waves["frequency"],
            "wavelength": waves["wavelength"],
            "a_over_s0": complete["amplitude"].to_numpy() / complete["s0"].to_numpy(),
            "wavelength_over_D": np.asarray(waves["wavelength"]) / diameter,
            **physics_domain(complete["amplitude"].to_numpy(), waves["wavenumber"], complete["depth"].to_numpy(),
                             diameter, slope_forcing=~potential["rows"],
                             pair_carried=potential["pair_rows"] & pair_interaction_carried(
                                 waves["wavenumber"], complete["depth"].to_numpy(), diameter,
                                 disk_draft(complete["mass"].to_numpy(), diameter,
                                            complete["water_density"].to_numpy()))),
            "surge_added_mass": potential["surge_added_mass"],
            "surge_damping": potential["surge_damping"],
            "surge_rao_linear": potential["surge_rao_linear"],
            "drift_force_1": complete["M_d"].to_numpy() - complete["M_s"].to_numpy(),
            "drift_force_2": complete["M_d"].to_numpy() + complete["M_s"].to_numpy(),
        }

    def add(self, start: int, stop: int, raw: dict) -> None:
        """The outputs ``raw`` (``two_disk.download_outputs``) of the shard that launched cases
        start..stop of the launch order: its summary columns, events and traces, at its cases' rows
        (in blocks of at least ``block_cases``, shared among the host threads where there are)."""
        rows = _shard_rows(start, stop, self.order)
        row_numbers = np.arange(start, stop) if isinstance(rows, slice) else rows
        count = stop - start
        if self.columns is None:
            outputs = self._add_block(row_numbers[:1], _raw_block(raw, 0, 1))  # the columns' types
            self.columns = {name: np.empty(len(self.complete), dtype=values.dtype) for name, values in outputs.items()}
        blocks = max(1, count // self.block_cases)
        bounds = [int(bound) for bound in np.linspace(0, count, blocks + 1)]
        work = [(row_numbers[a:b], _raw_block(raw, a, b)) for a, b in zip(bounds[:-1], bounds[1:])]
        if self.pool is None or len(work) == 1:
            for block_rows, block_raw in work:
                self._add_block(block_rows, block_raw, write=True)
        else:
            list(self.pool.map(lambda item: self._add_block(*item, write=True), work))
        local = self.slots[rows]
        traced = local[local >= 0]
        if len(traced):
            self.trajectory[traced] = raw["trajectory"][: len(traced)]

    def _add_block(self, rows: np.ndarray, raw: dict, write: bool = False) -> dict:
        """The summary columns and events of the cases ``rows`` (table rows) from their outputs ``raw``."""
        outputs = _case_outputs(raw, {name: values[rows] for name, values in self.inputs.items()},
                                self.event_capacity)
        if not write:
            return outputs
        for name, values in outputs.items():
            self.columns[name][rows] = values
        failed = (raw["status"] & FAILED_BITS) != 0
        self.failed[rows] = failed
        events = _shard_events(raw, rows, failed)
        self.logged[rows] = events.pop("logged")
        self.events.append(events)  # list.append is atomic: blocks in threads may add at once
        return outputs

    def finish(self, sample_interval: float, slot_of: dict, settings: dict) -> SimulationResult:
        """The summary, events and trajectories tables, in the table's order."""
        self.derive()
        return SimulationResult(summary=self._summary(), events=self._events(),
                                trajectories=self._trajectories(sample_interval, slot_of), settings=settings)

    def _summary(self) -> pd.DataFrame:
        complete, derived, failed = self.complete, self.derived, self.failed
        follows = self.potential.get("pair_follows")
        if follows is not None and follows.any():
            _drifts_at_mean_gap(complete, self.waves, follows, self.columns["separation_mean"], derived)
        # One frame built from its columns without copying them (copy=False keeps a block per column:
        # consolidating 90 columns of 10⁶ cases into blocks, and concatenating the outputs to the inputs,
        # took most of the tables' time); an input the dispersion relation completes (frequency) takes
        # its output's values in its place.
        columns = {**derived, **self.columns, "regime": REGIMES.take(self.columns["regime"]),
                   "status": _status_column(self.columns["status"])}
        inputs = {name: columns.pop(name) if name in columns else complete[name] for name in complete.columns}
        summary = pd.DataFrame({**inputs, **columns}, index=complete.index, copy=False)
        if failed.any():
            numeric = [name for name in SUMMARY_OUTPUT_COLUMNS
                       if name not in ("status", "regime", "steps_accepted", "steps_rejected", "rafted", "overwash")]
            for name in numeric:
                summary[name] = summary[name].astype(np.float64)
            summary.loc[failed, numeric] = np.nan
            summary.loc[failed, "regime"] = None
        return summary

    def _events(self) -> pd.DataFrame:
        # Case r's events go to rows offsets[r] + k of the table: the shards' events, each in its
        # launch order, are put in the table's order by one scatter per column.
        offsets = two_disk.event_offsets(self.logged, self.event_capacity)  # logged: at most the capacity
        names = ("row", "k", "t", "v1", "v2", "v_col", "kind_code")
        if len(self.events) == 1 and self.order is None:
            table = self.events[0]
        else:
            table = {name: np.empty(int(offsets[-1]), dtype=self.events[0][name].dtype) for name in names}
            destinations = [offsets[part["row"]] + part["k"] for part in self.events]

            def scatter(name):
                for part, destination in zip(self.events, destinations):
                    table[name][destination] = part[name]
            if self.pool is None:
                for name in names:
                    scatter(name)
            else:
                list(self.pool.map(scatter, names))
        return pd.DataFrame(copy=False, data={
            "case": self.complete.index.take(table["row"]),
            "k": table["k"],
            "t": table["t"],
            "v1": table["v1"],
            "v2": table["v2"],
            "v_col": table["v_col"],
            "kind": EVENT_KINDS.take(table["kind_code"]),
        })

    def _trajectories(self, sample_interval: float, slot_of: dict) -> pd.DataFrame:
        frames = []
        labels = self.complete.index
        for label, slot in slot_of.items():
            position = labels.get_loc(label)
            if self.failed[position]:
                continue
            n = int(math.floor(float(self.complete["duration"].iloc[position]) / sample_interval * (1 + 1e-12))) + 1
            samples = self.trajectory[slot, :n]
            frames.append(pd.DataFrame({
                "case": [label] * n,
                "t": np.arange(n) * sample_interval,
                "X1": samples[:, 0], "X2": samples[:, 1], "V1": samples[:, 2], "V2": samples[:, 3],
            }))
        columns = ["case", "t", "X1", "X2", "V1", "V2"]
        return pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=columns)
