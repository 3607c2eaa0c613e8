"""simulate_chains(): many independent 1D chains of floes, one row per chain in, tables out.

Beyond the paper: N floes on a line (Shen & Ackley 1991), each forced by Eq. 5 at its own
position (or, with forcing = "potential", by each sea component's linear potential-flow
excitation, ``potential_coefficients``), under a regular wave or a JONSWAP sea, colliding with its
neighbours by restitution (unequal masses) or a spring–dashpot, with periodic, open or moored
ends. The floes do not scatter waves onto each other: multiple scattering is left out.

Wave attenuation implied by the collisions (energy-flux balance): with a ∝ exp(−α x), the
wave energy flux F = E c_g = (1/16) ρ g H_s² c_g [W/m] (for a regular wave H_s = 2√2 a)
obeys dF/dx = −2α F = −ε_d, where ε_d [W/m²] is the energy the collisions dissipate per unit
time per unit sea-surface area; so α = ε_d / (2 F) [1/m].
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from tqdm import tqdm

from .cases import INPUT_COLUMNS, InputColumn, boolean_column, check_floating, default_t_m
from .device import load_kernels, resolve_device, warp
from .dispersion import angular_frequency, group_velocity
from .hydrodynamics import RADIATION_MEMORY_PERIODS, TableRangeError, disk_draft, disk_hydrodynamics, shipped_table
from .pair_hydrodynamics import pair_hydrodynamics, shipped_pair_table
from .measures import MERGE_RADIUS
from .options import CHAIN_FORCINGS
from .kernels import chain as kernels
from .schema import CHAIN_EVENT_COLUMNS, CHAIN_FLOE_COLUMNS, CHAIN_SUMMARY_COLUMNS, DOMAIN_COLUMNS
from .sea import SeaComponents, sea_components
from .status import failed, join_words
from .validity import pair_interaction_carried, physics_domain, water_can_reach_edge

BOUNDARIES = {"open": 0, "periodic": 1, "moored": 2}
CONTACTS = {"hard": 0, "soft": 1}
FORCING_MODELS = {"slope": 0, "potential": 1, "pair": 2}


def _shared(name: str, meaning: str | None = None) -> InputColumn:
    """A two-disk input column reused by the chains (same default, unit and range)."""
    column = INPUT_COLUMNS[name]
    return column if meaning is None else dataclasses.replace(column, meaning=meaning)


#: Chain input columns (one row per chain): the two-disk model's own columns where the physics is
#: the same (``floewarp.INPUT_COLUMNS``: same defaults, units and ranges), and the chain's own.
CHAIN_COLUMNS: dict[str, InputColumn] = {
    "floe_count": InputColumn(16, "-", "floes in the chain", 1, integer=True),
    "diameter": _shared("diameter", "floe diameter D (the mean, with diameter_spread)"),
    "diameter_spread": InputColumn(0.0, "-", "relative half-width of a uniform spread of diameters (below 1: diameters stay positive)",
                                   0.0, 1.0, high_open=True),
    "thickness": _shared("thickness", "floe thickness (mass = ice_density × area × thickness)"),
    "ice_density": InputColumn(636.0, "kg/m^3", "floe density (mass = density x area x thickness)", 0.0, low_open=True),
    "concentration": InputColumn(0.95, "-", "fraction of the line covered by floes", 0.0, 1.0, low_open=True),
    "boundary": InputColumn("periodic", "-", "ends of the chain: moored ends have the mooring K, C",
                            choices=tuple(BOUNDARIES)),
    "contact": InputColumn("hard", "-", "'hard' (restitution) or 'soft' (spring-dashpot)", choices=tuple(CONTACTS)),
    "restitution": _shared("restitution"),
    "contact_stiffness": InputColumn(1000.0, "N/m", "spring of the soft contact", 0.0),
    "contact_damping": InputColumn(1.0, "N s/m", "dashpot of the soft contact", 0.0),
    # A hard contact slower than this V_col is plastic (ε = 0: the pair moves as one until the forces
    # pull it apart). 1 mm/s is below what the paper's tracking resolves (10-sample fits of 200 Hz
    # tracks with ~0.1 mm noise: ~2 mm/s), and it ends the shrinking bounces of a floe pressed
    # against its neighbour after log(v0 / 1 mm/s) / log(1/ε) of them (inelastic collapse,
    # McNamara & Young 1992; a resting-contact threshold as in Baraff 1994).
    "plastic_speed": InputColumn(1.0e-3, "m/s", "V_col below which a hard contact is plastic (the pair moves as one)", 0.0),
    # Impacts: collisions of V_col ≥ 5 mm/s, below the weakest collision the paper reports (12 mm/s
    # at 1.1 Hz, a/s0 = 0.5) and above what its tracking resolves.
    "impact_speed": InputColumn(5.0e-3, "m/s", "V_col from which a collision counts as an impact", 0.0),
    # Impacts of one pair within 2 s of the first of a group are one, as the paper's Sec. II C merges
    # detections within a 2 s radius (the toolkit's DetectionOptions.merge_radius, the same constant).
    "merge_radius": InputColumn(MERGE_RADIUS, "s", "impacts of one pair within this of its group's first count once", 0.0),
    "average_start": InputColumn(0.0, "s", "start of the window over which energy flows and contact forces are averaged", 0.0),
    "held": InputColumn(0, "-", "1: floes held in place (V = 0), the drag-only limit of the attenuation", 0, 1, integer=True),
    "sea": InputColumn("regular", "-", "'regular' (one component) or 'jonswap'", choices=("regular", "jonswap")),
    "frequency": _shared("frequency", "regular-wave frequency f"),
    "amplitude": _shared("amplitude", "regular-wave amplitude"),
    "phase": _shared("phase", "regular-wave phase at x = 0, t = 0"),
    "hs": InputColumn(1.0, "m", "JONSWAP significant wave height", 0.0),
    "tp": InputColumn(10.0, "s", "JONSWAP peak period", 0.0, low_open=True),
    "gamma": InputColumn(3.3, "-", "JONSWAP peak enhancement", 1.0),
    "components": InputColumn(32, "-", "JONSWAP components", 1, integer=True),
    "seed": InputColumn(0, "-", "seed of the JONSWAP phases and diameter spread", 0, integer=True),
    "depth": _shared("depth"),
    "attenuation": InputColumn(0.0, "1/m", "exponential amplitude decay along x (not with periodic ends)", 0.0),
    "t_s": _shared("t_s"),
    "beta": _shared("beta"),
    "c_m": _shared("c_m"),
    "c_d": _shared("c_d"),
    "K": _shared("K", "mooring spring of each moored end floe"),
    "C": _shared("C", "mooring damping of each moored end floe"),
    "M_d": _shared("M_d", "drift force per floe (Eq. 15)"),
    "kappa": _shared("kappa"),
    "t_m": _shared("t_m"),
    "water_density": _shared("water_density"),
    "gravity": _shared("gravity"),
    "duration": _shared("duration", "simulated time"),
    "edge_barrier": _shared("edge_barrier", "the floes carry edge barriers (the default, as the paper's disks): no "
                                            "rafting; False: contacts whose edges pass one above the other raft "
                                            "(hard contact only), and water over an edge counts as overwash"),
    "barrier_height": _shared("barrier_height"),
    "raft_friction": _shared("raft_friction"),
    "forcing": dataclasses.replace(
        INPUT_COLUMNS["forcing"], choices=CHAIN_FORCINGS,
        meaning="surge model of the floes: 'slope' (Eq. 5), 'potential' (linear potential flow, each sea "
                "component's excitation; uniform floes only) or 'pair' (the potential forcing with each floe's "
                "excitation and mean drift changed by its two neighbours at their running-mean gaps, through the "
                "pair table, each sea component's at its own kD; uniform floes, no M_d)"),
}
#: Chain columns of earlier versions and their names now: ``resting_speed`` (the two-disk model's
#: option of that name is another threshold, 1 µm/s below which a contact is not counted) and
#: ``merge_window`` (the toolkit's and the paper's merge radius).
RENAMED_CHAIN_COLUMNS = {"resting_speed": "plastic_speed", "merge_window": "merge_radius"}
#: Per-floe table columns (optional ``floes`` argument): chain label, position [m], diameter [m],
#: mass [kg], velocity [m/s] (initial).
FLOE_COLUMNS = ("chain", "position", "diameter", "mass", "velocity")
#: Column descriptions of the chain tables, for the table writer.
CHAIN_SUMMARY_SCHEMAS = (CHAIN_SUMMARY_COLUMNS, CHAIN_COLUMNS)
CHAIN_FLOE_SCHEMAS = (CHAIN_FLOE_COLUMNS,)
CHAIN_EVENT_SCHEMAS = (CHAIN_EVENT_COLUMNS,)


@dataclass
class ChainResult:
    """summary: one row per chain (inputs and statistics); floes: final state per floe (optional);
    events: one row per logged collision (optional); timings [s]."""

    summary: pd.DataFrame
    floes: pd.DataFrame
    events: pd.DataFrame
    timings: dict = field(default_factory=dict)


def _bad(frame, mask):
    labels = list(frame.index[mask])
    return ", ".join(repr(x) for x in labels[:10]) + (f" and {len(labels) - 10} more" if len(labels) > 10 else "")


def validate_chains(chains: pd.DataFrame) -> pd.DataFrame:
    """Complete a chains table with defaults and check it; ValueError names column, rows, range."""
    if not isinstance(chains, pd.DataFrame) or len(chains) == 0:
        raise ValueError("chains must be a non-empty pandas DataFrame, one row per chain")
    if not chains.index.is_unique:
        raise ValueError("chains index has duplicate labels; each chain needs its own label (use reset_index())")
    renamed = {c: RENAMED_CHAIN_COLUMNS[c] for c in chains.columns if c in RENAMED_CHAIN_COLUMNS}
    if renamed:
        raise ValueError(f"chain column(s) {sorted(renamed)} are now called {[renamed[c] for c in sorted(renamed)]} "
                         "(the same quantities): rename them")
    unknown = [c for c in chains.columns if c not in CHAIN_COLUMNS]
    if unknown:
        raise ValueError(f"unknown chain column(s) {unknown}; allowed: {sorted(CHAIN_COLUMNS)}")
    out = pd.DataFrame(index=chains.index)
    for name, column in CHAIN_COLUMNS.items():
        if name not in chains.columns:
            if name == "t_m":
                continue  # set below from t_s, as for two disks
            out[name] = column.default
            continue
        values = chains[name]
        if column.boolean:
            out[name] = boolean_column(chains, name, column)
            continue
        if column.choices:
            bad = ~values.isin(list(column.choices))
            if bad.any():
                raise ValueError(f"column '{name}' has {values[bad].iloc[0]!r} in row(s) {_bad(chains, bad.to_numpy())}; "
                                 f"allowed: {sorted(column.choices)}")
            out[name] = values
            continue
        numbers = pd.to_numeric(values, errors="coerce").to_numpy(dtype=np.float64)
        bad = ~np.isfinite(numbers)
        if bad.any():
            raise ValueError(f"column '{name}' has NaN, inf or text in row(s) {_bad(chains, bad)} [{column.unit}]")
        bad = column.out_of_range(numbers)
        if bad.any():
            raise ValueError(f"column '{name}' out of range in row(s) {_bad(chains, bad)} (values {numbers[bad][:5].tolist()}); "
                             f"allowed range {column.describe_range()} {column.unit}")
        out[name] = numbers.astype(np.int64) if column.integer else numbers
    if "t_m" not in chains.columns:
        out["t_m"] = default_t_m(out["t_s"].to_numpy())
    out = out[list(CHAIN_COLUMNS)]
    periodic_decay = (out["boundary"] == "periodic") & (out["attenuation"] > 0)
    if periodic_decay.any():
        raise ValueError(f"column 'attenuation' > 0 with periodic ends in row(s) {_bad(out, periodic_decay.to_numpy())}: "
                         "a decaying sea is not periodic; use 'open' or 'moored' ends")
    for forcing in ("potential", "pair"):
        spread = (out["forcing"] == forcing) & (out["diameter_spread"] > 0)
        if spread.any():
            raise ValueError(f"forcing '{forcing}' with diameter_spread > 0 in row(s) {_bad(out, spread.to_numpy())}: the "
                             f"{forcing} forcing packs one floe's coefficients per sea component, so its floes must be "
                             "alike (diameter_spread = 0)")
    pair_drift = (out["forcing"] == "pair") & (out["M_d"] != 0)
    if pair_drift.any():
        raise ValueError(f"column 'M_d' nonzero with forcing 'pair' in row(s) {_bad(out, pair_drift.to_numpy())}: under "
                         "the pair forcing each floe's drift comes from the pair table (floe table column "
                         "'drift_force'); leave M_d at 0")
    soft_rafting = ~out["edge_barrier"].astype(bool) & (out["contact"] == "soft")
    if soft_rafting.any():
        raise ValueError(f"column 'edge_barrier' False with contact 'soft' in row(s) {_bad(out, soft_rafting.to_numpy())}: "
                         "rafting is modelled for hard contact only; use contact 'hard' or edge_barrier True")
    no_energy = (out["sea"] == "jonswap") & (out["hs"] <= 0)
    if no_energy.any():
        raise ValueError(f"JONSWAP spectrum with no energy (hs = 0) in row(s) {_bad(out, no_energy.to_numpy())}; "
                         "for an unforced chain use sea 'regular' with amplitude 0")
    return out


def _layout_floes(complete, floes_table):
    """Per-floe arrays (diameter, mass, position, velocity) and per-chain domain length."""
    per_chain = []
    for label, row in complete.iterrows():
        n = int(row["floe_count"])
        rng = np.random.default_rng([int(row["seed"]), 7])
        if floes_table is not None and label in set(floes_table["chain"]):
            own = floes_table[floes_table["chain"] == label]
            if len(own) != n:
                raise ValueError(f"floes table has {len(own)} floes for chain {label!r}, floe_count says {n}")
            diameter = own["diameter"].to_numpy(float) if "diameter" in own else np.full(n, row["diameter"])
            mass = own["mass"].to_numpy(float) if "mass" in own else row["ice_density"] * np.pi * diameter**2 / 4 * row["thickness"]
            mass_columns = "floes table column 'mass' and chain column 'thickness'" if "mass" in own \
                else "chain columns 'ice_density' and 'thickness'"
            position = own["position"].to_numpy(float)
            velocity = own["velocity"].to_numpy(float) if "velocity" in own else np.zeros(n)
            length = (position[-1] - position[0]) + 0.5 * (diameter[0] + diameter[-1]) + (diameter.mean() * (1 / row["concentration"] - 1))
        else:
            diameter = row["diameter"] * (1 + row["diameter_spread"] * rng.uniform(-1, 1, n))
            mass = row["ice_density"] * np.pi * diameter**2 / 4 * row["thickness"]
            mass_columns = "chain columns 'ice_density' and 'thickness'"
            gap = diameter.mean() * (1 / row["concentration"] - 1)
            edges = np.concatenate([[0.0], np.cumsum(diameter[:-1] / 2 + diameter[1:] / 2 + gap)])
            position = edges
            velocity = np.zeros(n)
            length = float(np.sum(diameter) + n * gap)
        if np.any(diameter <= 0) or np.any(mass <= 0):
            raise ValueError(f"chain {label!r}: non-positive floe diameter or mass")
        jonswap = row["sea"] == "jonswap"
        # A JONSWAP record's deepest trough is about Hs (the largest of some thousand Rayleigh troughs).
        check_floating(lambda mask: f"chain {label!r}, " + (f"all {n} floes" if mask.all() else
                                                            f"floe(s) {np.flatnonzero(mask)[:10].tolist()}"), mass, diameter,
                       row["thickness"], row["water_density"], row["depth"], row["hs"] if jonswap else row["amplitude"],
                       mass_columns=mass_columns, trough_column="hs" if jonswap else "amplitude")
        gaps = np.diff(position) - 0.5 * (diameter[1:] + diameter[:-1])
        if np.any(gaps < -1e-9):
            raise ValueError(f"chain {label!r}: floes {int(np.argmax(gaps < -1e-9))} and {int(np.argmax(gaps < -1e-9)) + 1} overlap initially "
                             f"(gap {gaps.min():.3g} m); lower the concentration or move them apart")
        if row["boundary"] == "periodic" and n >= 1:
            wrap_gap = position[0] + length - position[-1] - 0.5 * (diameter[0] + diameter[-1])
            if wrap_gap < -1e-12:
                raise ValueError(f"chain {label!r}: the periodic domain ({length:.3g} m) is too short for its floes")
        per_chain.append((diameter, mass, position, velocity, length))
    return per_chain


@dataclass
class ChainProblem:
    """What a chain run integrates, laid out for packing: the completed chains table, per-chain
    floe arrays (diameter, mass, position, velocity, length), the sea components of each chain
    (amplitude [m], wavenumber [1/m], omega [rad/s], phase [rad]), and amplitude profiles."""

    complete: pd.DataFrame
    per_chain: list
    components: list
    steps: int
    dt: float
    profiles: dict | None = None
    potential: dict = field(default_factory=dict)

    @property
    def c_m(self) -> np.ndarray:
        """Each chain's added-mass coefficient: its c_m, or A₁₁/m at the peak under the potential forcing."""
        return np.array([self.potential[label]["c_m"] if label in self.potential else row["c_m"]
                         for label, row in self.complete.iterrows()])

    @property
    def counts(self) -> np.ndarray:
        return np.array([len(p[0]) for p in self.per_chain], dtype=np.int32)

    @property
    def offsets(self) -> np.ndarray:
        counts = self.counts
        return np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int32)

    @property
    def lengths(self) -> np.ndarray:
        return np.array([p[4] for p in self.per_chain])


def _check_options(dt, contact_rounds, event_capacity, floes_per_thread):
    if not (isinstance(dt, (int, float, np.floating)) and np.isfinite(dt) and dt > 0):
        raise ValueError(f"option 'dt' = {dt!r} must be positive [s]")
    if isinstance(contact_rounds, bool) or not isinstance(contact_rounds, (int, np.integer)) or contact_rounds < 1:
        raise ValueError(f"option 'contact_rounds' = {contact_rounds!r} must be a positive integer")
    if floes_per_thread is not None and (not isinstance(floes_per_thread, (int, np.integer)) or floes_per_thread < 1):
        raise ValueError(f"option 'floes_per_thread' = {floes_per_thread!r} must be a positive integer")
    if isinstance(event_capacity, bool) or not isinstance(event_capacity, (int, np.integer)) or event_capacity < 0:
        raise ValueError(f"option 'event_capacity' = {event_capacity!r} must be a non-negative integer")


def setup_chains(chains: pd.DataFrame, floes: pd.DataFrame | None, dt: float, profiles: dict | None = None) -> ChainProblem:
    """Phase 1 of a chain run: check the chains (and floes) table, lay the floes out, split the seas.

    profiles: optional {chain label: (start [m], step [m], amplitudes [m], shape (components, nodes))},
    each chain's component amplitudes along x (the coupled attenuation, ``floewarp.attenuation``)."""
    complete = validate_chains(chains)
    shortest = np.where(complete["sea"] == "jonswap", complete["tp"] / 3.0, 1.0 / complete["frequency"])
    if dt > shortest.min() / 20:
        raise ValueError(f"option 'dt' = {dt} s is above 1/20 of the shortest wave period ({shortest.min():.3g} s)")
    if floes is not None:
        missing = {"chain", "position"} - set(floes.columns)
        unknown = set(floes.columns) - set(FLOE_COLUMNS)
        if missing or unknown:
            raise ValueError(f"floes table: missing {sorted(missing)} / unknown {sorted(unknown)} columns; allowed {FLOE_COLUMNS}")
        strangers = sorted(set(floes["chain"]) - set(complete.index), key=str)
        if strangers:
            raise ValueError(f"floes table names chain(s) {strangers[:10]} that are not in the chains table "
                             f"(its chains: {list(complete.index)[:10]})")
    durations = complete["duration"].to_numpy()
    if not np.allclose(durations, durations[0]):
        raise ValueError("column 'duration' must be the same for every chain of one call (run groups separately)")
    per_chain = _layout_floes(complete, floes)
    lengths = np.array([p[4] for p in per_chain])
    components = [sea_components(row, length if row["boundary"] == "periodic" else None)
                  for (_, row), length in zip(complete.iterrows(), lengths)]
    if profiles:
        for label, (_start, step, amplitudes) in profiles.items():
            c = complete.index.get_loc(label)
            if complete["boundary"].iloc[c] == "periodic" or complete["attenuation"].iloc[c] > 0:
                raise ValueError(f"chain {label!r}: an amplitude profile needs open or moored ends and no 'attenuation'")
            if np.shape(amplitudes)[0] != len(components[c][0]) or np.shape(amplitudes)[1] < 2 or not step > 0:
                raise ValueError(f"chain {label!r}: the profile needs ({len(components[c][0])} components, >= 2 nodes) "
                                 f"amplitudes and a positive step, got {np.shape(amplitudes)} and {step}")
    if floes is not None:
        given = complete.index[complete["forcing"].isin(["potential", "pair"]) & complete.index.isin(set(floes["chain"]))]
        if len(given):
            raise ValueError(f"chain(s) {list(given)[:10]}: the potential and pair forcings need alike floes, so their "
                             "layout cannot come from a floes table (run them with forcing 'slope', or without the table)")
    potential = {}
    for c, (label, row) in enumerate(complete.iterrows()):
        if row["forcing"] == "potential":
            potential[label] = potential_coefficients(row, per_chain[c], components[c], label)
        elif row["forcing"] == "pair":
            potential[label] = pair_coefficients(row, per_chain[c], components[c], label)
    return ChainProblem(complete=complete, per_chain=per_chain, components=components,
                        steps=int(round(durations[0] / dt)), dt=dt, profiles=profiles or None, potential=potential)


def potential_coefficients(row, floes, components: SeaComponents, label) -> dict:
    """The potential forcing of one chain of alike floes (``floewarp.hydrodynamics``): for each sea
    component m, the excitation with the pitch coupling folded in, F₁*(ω_m) [N/m] per unit
    amplitude (complex); the added mass and radiation damping at the peak component (the largest
    amplitude), c_m = A₁₁(ω_p)/m and B₁₁(ω_p) [N s/m], B₁₁ acting on the floe's velocity less its
    running mean over RADIATION_MEMORY_PERIODS peak periods at every frequency (a single-frequency
    radiation model: the memory of the radiated waves across the spectrum is left out); and
    radiation_share, each component's part of the radiated power
    B₁₁ (V − V̄) V, in proportion to |F₁* a_m|² (the linear response of each frequency). Floes do not
    scatter onto each other (no multiple scattering).

    A JONSWAP tail reaches kD beyond the table (kD > its last node, waves much shorter than the
    floe): those components get no excitation, the limit the table tends to (a floe many
    wavelengths long averages their pressure out: its surge excitation at the last node is a few
    per cent of the peak's), their water velocity still drives the drag, and the chain's domain
    says ``table_edge`` (``components_beyond_table`` counts them). The peak must lie inside the
    table, and every component above its first node: TableRangeError names the component."""
    diameter, mass = float(floes[0][0]), float(floes[1][0])
    amplitude, wavenumber, omega, _ = components
    count = len(wavenumber)
    beyond = past_table(wavenumber, diameter)
    peak = int(np.argmax(amplitude))
    if beyond[peak]:
        beyond[:] = False  # the peak itself outside: refused below, naming it
    inside = ~beyond
    try:
        hydro = disk_hydrodynamics(wavenumber[inside], omega[inside], row["depth"], diameter, mass, row["thickness"],
                                   row["water_density"], row["gravity"],
                                   labels=[f"{label}, component {m}" for m in np.flatnonzero(inside)])
    except TableRangeError as error:
        raise TableRangeError(f"chain {label!r} (forcing 'potential'): {error}") from None
    folded = np.zeros(count, dtype=complex)
    folded[inside] = hydro["folded_surge_excitation"]
    at_peak = int(np.count_nonzero(inside[:peak]))  # the peak's row among the solved components
    power = np.abs(folded * amplitude) ** 2
    return {"excitation": folded, "c_m": float(hydro["surge_added_mass"][at_peak] / mass),
            "surge_added_mass": float(hydro["surge_added_mass"][at_peak]),
            "surge_damping": float(hydro["surge_damping"][at_peak]),
            "radiation_share": power / power.sum() if power.sum() > 0 else np.full(count, 1.0 / count),
            "components_beyond_table": int(beyond.sum())}


def pair_coefficients(row, floes, components: SeaComponents, label) -> dict:
    """The pair forcing of one chain of alike floes: the potential forcing of a lone floe
    (``potential_coefficients``), and, for each sea component m at its own kD, the pair's
    interaction at every gap node of the pair table (``floewarp.pair_hydrodynamics``, free disks):
    the ratio of the back (up-wave) and of the front disk's folded surge excitation to the lone
    floe's (complex), and each one's mean drift coefficient less the lone floe's [N/m²].
    ``kernels.chain_pair`` composes a floe's forcing from the two pairs it belongs to, component
    by component; its mean drift is the sum of the components' drifts (the mean of a quadratic
    force in a sea of many components is the sum of each component's, the slow drift of their
    differences left out).

    A regular wave, or a JONSWAP sea's peak, outside the pair table's kD range is refused
    (TableRangeError names the chain). A JONSWAP sea's other components outside it take the
    interaction of the table's nearest kD node (held, as the gap is held beyond the table's last
    gap node), and its lone drift coefficient at the lone table's nearest node where they are past
    that table too (their excitation is zero there, ``potential_coefficients``); the summary's
    ``components_beyond_table`` counts the components outside the pair table's kD range, and the
    domain says ``table_edge``. Returns the potential forcing's dict with ``pair_nodes`` (log
    s/D), ``pair_rows`` (one row of the kernel's pair table per component) and
    ``drift_coefficient`` (the lone floe's, per component)."""
    coefficients = potential_coefficients(row, floes, components, label)
    diameter, mass = float(floes[0][0]), float(floes[1][0])
    amplitude, wavenumber, omega, _phase = components
    table = shipped_pair_table()
    nodes = table.gap
    count = len(wavenumber)
    kd = wavenumber * diameter
    peak = int(np.argmax(amplitude))

    def at_nearest_node(low, high, moved):
        """Each component's (wavenumber, frequency), the ``moved`` ones at the nearest of kD = low,
        high (the frequency of that wavenumber on this water)."""
        nearest = np.where(moved, np.clip(kd, low, high) / diameter, wavenumber)
        return nearest, np.where(moved, angular_frequency(nearest, row["depth"], row["gravity"]), omega)

    held = ((kd < table.kd[0]) | (kd > table.kd[-1])) & (np.arange(count) != peak)
    held_wavenumber, held_omega = at_nearest_node(table.kd[0], table.kd[-1], held)
    lone_kd = shipped_table().ranges()["kD"]
    lone_wavenumber, lone_omega = at_nearest_node(*lone_kd, (kd < lone_kd[0]) | (kd > lone_kd[1]))
    properties = (row["depth"], diameter, mass, row["thickness"], row["water_density"], row["gravity"])
    lone_drift = disk_hydrodynamics(lone_wavenumber, lone_omega, *properties)["drift_coefficient"]
    lone = disk_hydrodynamics(held_wavenumber, held_omega, *properties)
    try:
        pair = pair_hydrodynamics(np.repeat(held_wavenumber, nodes.size), np.repeat(held_omega, nodes.size), *properties,
                                  np.tile(nodes, count),
                                  labels=[f"{label}{f', component {m}' if count > 1 else ''}, s/D {gap:g}"
                                          for m in range(count) for gap in nodes])
    except TableRangeError as error:
        raise TableRangeError(f"chain {label!r} (forcing 'pair'): {error}") from None
    folded = pair["folded_surge_excitation"].reshape(count, nodes.size, 2)
    ratio = folded / np.asarray(lone["folded_surge_excitation"]).reshape(count, 1, 1)
    drift_change = pair["drift_coefficient"].reshape(count, nodes.size, 2) - np.asarray(
        lone["drift_coefficient"]).reshape(count, 1, 1)
    slots = np.stack([ratio[..., 0].real, ratio[..., 0].imag, ratio[..., 1].real, ratio[..., 1].imag,
                      drift_change[..., 0], drift_change[..., 1]], axis=-1)
    rows = np.concatenate([np.broadcast_to(np.log(nodes), (count, nodes.size)), slots.reshape(count, -1)], axis=1)
    return {**coefficients, "pair_nodes": np.log(nodes), "pair_rows": rows,
            "drift_coefficient": np.asarray(lone_drift, dtype=np.float64).reshape(count),
            "components_beyond_table": int(held.sum())}


def initial_mean_gaps(problem: ChainProblem) -> np.ndarray:
    """The running-mean gap [m] each pair forcing starts from, per floe (the pair whose back floe it
    is): its centre gap at rest, the distance less the two radii (0 under other forcings, and for
    a floe with no down-wave neighbour)."""
    gaps = []
    for (label, row), (diameter, _mass, position, _velocity, length) in zip(problem.complete.iterrows(), problem.per_chain):
        gap = np.zeros(len(position))
        if label in problem.potential and "pair_rows" in problem.potential[label] and len(position) >= 2:
            gap[:-1] = np.diff(position) - 0.5 * (diameter[1:] + diameter[:-1])
            if row["boundary"] == "periodic":
                gap[-1] = position[0] + length - position[-1] - 0.5 * (diameter[0] + diameter[-1])
        gaps.append(gap)
    return np.concatenate(gaps)


def pack_chains(problem: ChainProblem, device, wp, event_capacity: int = 0, resolve_components: bool = False):
    """Phase 2: the problem as the kernels' structs of arrays on ``device``: (sea, layout, state,
    stats, clock). resolve_components allocates the per-floe, per-component power accumulators."""
    complete, per_chain, components = problem.complete, problem.per_chain, problem.components
    counts, offsets, lengths = problem.counts, problem.offsets, problem.lengths
    total = int(counts.sum())
    diameter = np.concatenate([p[0] for p in per_chain])
    mass = np.concatenate([p[1] for p in per_chain])
    position = np.concatenate([p[2] for p in per_chain])
    velocity = np.concatenate([p[3] for p in per_chain])
    floe_chain = np.repeat(np.arange(len(per_chain), dtype=np.int32), counts)
    component_count = np.array([len(c[0]) for c in components], dtype=np.int32)
    component_offset = np.concatenate([[0], np.cumsum(component_count)[:-1]]).astype(np.int32)
    depth_of = np.repeat(complete["depth"].to_numpy(), component_count)
    wavenumber = np.concatenate([c[1] for c in components])

    def f64(values):
        return wp.array(np.ascontiguousarray(values, dtype=np.float64), dtype=wp.float64, device=device)

    def i32(values):
        return wp.array(np.ascontiguousarray(values, dtype=np.int32), dtype=wp.int32, device=device)

    sea = kernels.ChainSea()
    sea.component_offset, sea.component_count = i32(component_offset), i32(component_count)
    sea.amplitude = f64(np.concatenate([c[0] for c in components]))
    sea.wavenumber = f64(wavenumber)
    sea.omega = f64(np.concatenate([c[2] for c in components]))
    sea.phase = f64(np.concatenate([c[3] for c in components]))
    sea.coth_kh = f64(1 / np.tanh(wavenumber * depth_of))
    for name in ("t_s", "beta", "attenuation", "c_d", "water_density", "gravity", "M_d", "kappa", "t_m"):
        setattr(sea, name, f64(complete[name].to_numpy()))
    sea.c_m = f64(problem.c_m)
    # The potential forcing's constants: per component, the excitation's coefficients of a sin θ and
    # a cos θ and the share of the radiated power; per chain, the model and B₁₁ (zero: slope).
    excitation = np.zeros(len(wavenumber), dtype=complex)
    share = np.zeros(len(wavenumber))
    damping = np.zeros(len(per_chain))
    for label, coefficients in problem.potential.items():
        c = complete.index.get_loc(label)
        run = slice(component_offset[c], component_offset[c] + component_count[c])
        excitation[run] = coefficients["excitation"]
        share[run] = coefficients["radiation_share"]
        damping[c] = coefficients["surge_damping"]
    sea.excitation_sin, sea.excitation_cos = f64(excitation.real), f64(excitation.imag)
    sea.radiation_share = f64(share)
    sea.radiation_damping = f64(damping)
    peak_periods = np.array([2 * np.pi / c[2][np.argmax(c[0])] for c in components])
    sea.radiation_memory = f64(RADIATION_MEMORY_PERIODS * peak_periods)
    sea.forcing_model = i32([FORCING_MODELS[f] for f in complete["forcing"]])
    # The pair forcing's rows of the pair table, one per sea component (kernels.chain_pair); one
    # column of zeros without.
    rows = {label: coefficients["pair_rows"] for label, coefficients in problem.potential.items() if "pair_rows" in coefficients}
    pair_table = np.zeros((len(wavenumber), max([r.shape[1] for r in rows.values()], default=1)))
    pair_nodes = np.zeros(len(per_chain), dtype=np.int32)
    drift_coefficient = np.zeros(len(wavenumber))
    for label, chain_rows in rows.items():
        c = complete.index.get_loc(label)
        run = slice(component_offset[c], component_offset[c] + component_count[c])
        pair_table[run, :chain_rows.shape[1]] = chain_rows
        pair_nodes[c] = len(problem.potential[label]["pair_nodes"])
        drift_coefficient[run] = problem.potential[label]["drift_coefficient"]
    sea.pair_table = wp.array(pair_table, dtype=wp.float64, device=device)
    sea.pair_nodes, sea.drift_coefficient = i32(pair_nodes), f64(drift_coefficient)
    sea.origin = f64(position[offsets])
    nodes = np.zeros(len(per_chain), dtype=np.int32)
    profile_start = np.zeros(len(per_chain))
    profile_step = np.ones(len(per_chain))
    width = max([np.shape(a)[1] for _, _, a in (problem.profiles or {}).values()], default=1)
    profile = np.zeros((len(wavenumber), width))
    for label, (start, step, amplitudes) in (problem.profiles or {}).items():
        c = complete.index.get_loc(label)
        amplitudes = np.asarray(amplitudes, dtype=np.float64)
        nodes[c], profile_start[c], profile_step[c] = amplitudes.shape[1], start, step
        profile[component_offset[c]:component_offset[c] + component_count[c], :amplitudes.shape[1]] = amplitudes
    sea.profile_nodes, sea.profile_start, sea.profile_step = i32(nodes), f64(profile_start), f64(profile_step)
    sea.profile = wp.array(profile, dtype=wp.float64, device=device)
    layout = kernels.ChainLayout()
    layout.floe_offset, layout.floe_count = i32(offsets), i32(counts)
    layout.boundary = i32([BOUNDARIES[b] for b in complete["boundary"]])
    layout.length = f64(lengths)
    layout.contact = i32([CONTACTS[c] for c in complete["contact"]])
    # The struct's fields carry the chains table's column names.
    for name in ("restitution", "contact_stiffness", "contact_damping", "K", "C", "plastic_speed", "impact_speed",
                 "merge_radius", "average_start"):
        setattr(layout, name, f64(complete[name].to_numpy()))
    layout.held = i32(complete["held"].to_numpy())
    layout.c_m = f64(problem.c_m)
    layout.floe_chain = i32(floe_chain)
    layout.edge_barrier = i32(complete["edge_barrier"].astype(bool).to_numpy())
    for name in ("barrier_height", "raft_friction", "thickness"):
        setattr(layout, name, f64(complete[name].to_numpy()))
    layout.overwash_stride = i32(overwash_stride(problem))
    state = kernels.Floes()
    state.diameter, state.mass, state.rest_position = f64(diameter), f64(mass), f64(position)
    # Double-buffered state: row step % 2 starts the step, the other row receives it.
    state.position = f64(np.stack([position, position]))
    state.velocity = f64(np.stack([velocity, velocity]))
    state.half_extent = f64(np.stack([diameter / 2, diameter / 2]))
    mean_gap = initial_mean_gaps(problem)
    state.mean_gap = f64(np.stack([mean_gap, mean_gap]))
    regions = -(-total // int(kernels.REGION_FLOES))
    for name, size in (("touched", total), ("active_region", regions), ("contact_stamp", total),
                       ("cluster_start", total), ("cluster_end", total), ("cluster_region", regions),
                       ("block_previous", total)):
        setattr(state, name, wp.zeros(size, dtype=wp.int32, device=device))
    for name in ("block_mass", "block_momentum", "velocity_before", "free_force", "mean_velocity", "drift_force"):
        setattr(state, name, wp.zeros(total, dtype=wp.float64, device=device))
    state.raft_state = wp.zeros(total, dtype=wp.int32, device=device)
    stats = kernels.PairStatistics()
    for name in ("collisions", "contact_events", "impacts", "pair_stamp", "in_contact", "floe_contact_steps",
                 "rafting_events", "raft_steps", "raft_stops", "overwash_samples"):
        setattr(stats, name, wp.zeros(total, dtype=wp.int32, device=device))
    for name in ("v_col_sum", "dissipated", "contact_impulse", "max_overlap", "wave_power", "drag_loss", "mooring_loss",
                 "start_energy", "wave_force"):
        setattr(stats, name, wp.zeros(total, dtype=wp.float64, device=device))
    stats.impact_group = wp.full(total, -1.0e300, dtype=wp.float64, device=device)
    width = int(component_count.max()) if resolve_components else 1
    # Shape (0, 1) when not resolved: the kernels test shape[0] > f before they accumulate.
    stats.component_power = wp.zeros((total if resolve_components else 0, width), dtype=wp.float64, device=device)
    chain_count = len(per_chain)
    stats.v_col_histogram = wp.zeros((chain_count, 64), dtype=wp.int32, device=device)
    stats.unresolved = wp.zeros(chain_count, dtype=wp.int32, device=device)
    stats.event_count = wp.zeros(chain_count, dtype=wp.int32, device=device)
    capacity = max(event_capacity, 1)
    stats.event_time = wp.zeros((chain_count, capacity), dtype=wp.float64, device=device)
    stats.event_pair = wp.zeros((chain_count, capacity), dtype=wp.int32, device=device)
    stats.event_v_back = wp.zeros((chain_count, capacity), dtype=wp.float64, device=device)
    stats.event_v_front = wp.zeros((chain_count, capacity), dtype=wp.float64, device=device)
    clock = wp.zeros(1, dtype=wp.int32, device=device)
    return sea, layout, state, stats, clock


@dataclass
class PassSchedule:
    """Phase 3: how a step's kernels are launched: floes per RK4 thread (``run``), the back floes of
    the pairs across runs for ``detect_contacts``, the pass parities present, the RK4 kernels of
    the kinds of sea present, and the regions per pass thread."""

    run: int
    back_floes: object
    detect_dim: int
    parities: list
    advance_kernels: list
    regions: int
    region_run: int


#: Overwash samples per peak wave period (``kernels.chain.sample_overwash``).
OVERWASH_SAMPLES_PER_PERIOD = 16


def overwash_stride(problem) -> np.ndarray:
    """Steps between two overwash samples of each chain: a sixteenth of its peak period, at least one."""
    periods = np.array([2 * np.pi / c[2][np.argmax(c[0])] for c in problem.components])
    return np.maximum(np.round(periods / (OVERWASH_SAMPLES_PER_PERIOD * problem.dt)), 1).astype(np.int32)


def overwash_possible(problem) -> np.ndarray:
    """Per chain: whether water can rise over a floe's edge at all (``validity.water_can_reach_edge``):
    floes on the surface see |η| and |ζ| at most Σ a_m (the largest profile amplitude of a coupled
    sea) and a tilt at most Σ a_m k_m, against the lowest freeboard T − d (the heaviest floe), plus
    the barrier. An attenuating sea (amplitudes may exceed a_m up-wave of the origin) always may.
    Where no chain can, the step leaves out the overwash kernel."""
    possible = []
    for c, (label, row) in enumerate(problem.complete.iterrows()):
        amplitude, wavenumber = problem.components[c].amplitude, problem.components[c].wavenumber
        if problem.profiles and label in problem.profiles:
            amplitude = np.max(np.asarray(problem.profiles[label][2], dtype=np.float64), axis=1)
        diameter, mass = problem.per_chain[c][0], problem.per_chain[c][1]
        lowest = row["thickness"] - np.max(disk_draft(mass, diameter, row["water_density"])) + (
            row["barrier_height"] if row["edge_barrier"] else 0.0)
        surface = float(np.sum(np.abs(amplitude)))
        possible.append(row["attenuation"] > 0 or bool(water_can_reach_edge(
            surface, surface, float(np.sum(np.abs(amplitude) * wavenumber)), float(np.max(diameter)), lowest)))
    return np.array(possible, dtype=bool)


def schedule_passes(problem: ChainProblem, device, wp, floes_per_thread) -> PassSchedule:
    counts = problem.counts
    total = int(counts.sum())
    offsets = problem.offsets
    index_in_chain = np.arange(total) - np.repeat(offsets, counts)
    floe_chain = np.repeat(np.arange(len(counts)), counts)
    boundary = problem.complete["boundary"].to_numpy()
    size = np.repeat(counts, counts)
    # The passes: even pairs, odd pairs, and (pass 2) the wrap-around pair of periodic chains with
    # an odd floe count, which shares a floe with pair 0 (kernels.pair_of).
    pass_of = np.where(index_in_chain < size - 1, index_in_chain % 2, -1)
    periodic_last = (boundary[floe_chain] == "periodic") & (index_in_chain == size - 1) & (size >= 2)
    pass_of = np.where(periodic_last, np.where(size % 2 == 1, 2, 1), pass_of)
    parities = [p for p in (0, 1, 2) if np.any(pass_of == p)]
    # Floes (or pairs) per thread of each kernel: one on a GPU; on a CPU core a run amortises the
    # copy of the kernel's arguments that Warp makes for every thread. The RK4 kernel classifies
    # the pairs inside its runs; detect_contacts takes those across two runs (and wrap-arounds).
    run = floes_per_thread or (1 if device.is_cuda else 256)
    has_pair = pass_of >= 0
    across = has_pair & ((np.arange(total) + 1) % run == 0) | periodic_last
    back_floes = wp.array(np.flatnonzero(across).astype(np.int32) if run > 1 else np.zeros(1, dtype=np.int32),
                          dtype=wp.int32, device=device)
    component_count = np.array([len(c[0]) for c in problem.components])
    spectral_pair = (problem.complete["forcing"] == "pair").to_numpy() & (component_count > 1)
    advance_kernels = [kernel for kernel, present in (
        (kernels.advance_regular_floes, np.any(component_count == 1)),
        (kernels.advance_spectral_floes, np.any((component_count > 1) & ~spectral_pair)),
        (kernels.advance_spectral_pair_floes, np.any(spectral_pair))) if present]
    regions = -(-total // int(kernels.REGION_FLOES))
    return PassSchedule(run=run, back_floes=back_floes, detect_dim=int(across.sum()) if run > 1 else total,
                        parities=parities, advance_kernels=advance_kernels, regions=regions,
                        region_run=max(run // int(kernels.REGION_FLOES), 1))


def step_commands(problem: ChainProblem, schedule: PassSchedule, arrays, dt: float, contact_rounds: int,
                  visit_every_pair: bool, energy_flows: bool, device, wp) -> list:
    """Phase 3b: one time step as a list of recorded kernel launches (``wp.launch(...,
    record_cmd=True)``), in order: free flight (and the pairs inside each run), the other pairs,
    the contact passes, the clusters they left, the clock. Every step launches the same kernels on
    the same arrays (the clock and the double-buffered state say which step it is), so the
    arguments are packed once here, not in every step: on the CPU, where a launch's packing
    costs more than a small chain's work, that is most of a step's time. Launches of no threads
    are left out."""
    sea, layout, state, stats, clock = arrays
    thread_count = -(-schedule.regions // schedule.region_run)
    launches = [(advance, -(-int(problem.counts.sum()) // schedule.run),
                 [sea, layout, state, stats, clock, dt, schedule.run, int(energy_flows)])
                for advance in schedule.advance_kernels]
    launches.append((kernels.detect_contacts, schedule.detect_dim,
                     [layout, state, stats, clock, schedule.back_floes, int(schedule.run > 1)]))
    if visit_every_pair:
        launches.append((kernels.mark_every_region, schedule.regions, [state, clock]))
    for contact_round in range(contact_rounds):
        for parity in schedule.parities:
            launches.append((kernels.resolve_pairs, thread_count, [sea, layout, state, stats, clock, dt, parity,
                                                                   1 if contact_round == 0 else 0, schedule.region_run]))
    launches.append((kernels.find_clusters, thread_count, [layout, state, clock, schedule.region_run]))
    launches.append((kernels.solve_clusters, thread_count, [layout, state, stats, clock, dt, schedule.region_run]))
    if overwash_possible(problem).any():
        launches.append((kernels.sample_overwash, int(problem.counts.sum()), [sea, layout, state, stats, clock, dt]))
    launches.append((kernels.tick, 1, [clock]))
    recorded = [wp.launch(kernel, dim=dim, inputs=inputs, device=device, record_cmd=True) for kernel, dim, inputs in launches]
    return [command for command in recorded if command is not None]


def simulate_chains(chains: pd.DataFrame, floes: pd.DataFrame | None = None, device: str = "cpu", *, dt: float = 1e-3,
                    contact_rounds: int = 2, event_capacity: int = 0, keep_floes: bool = False,
                    threads: int | None = None, visit_every_pair: bool = False,
                    floes_per_thread: int | None = None, cuda_graph: bool = True,
                    progress: bool = False, profiles: dict | None = None,
                    resolve_components: bool = False, energy_flows: bool = True) -> ChainResult:
    """Integrate every chain of ``chains`` (one row each, columns of ``CHAIN_COLUMNS``) for its duration.

    floes: optional per-floe table (``FLOE_COLUMNS``) replacing the generated layout of its chains.
    dt: fixed RK4 step [s] (at most 1/20 of the shortest wave period; a soft contact is sub-stepped
    on its own time scale). contact_rounds: even/odd pass rounds per step; whatever they leave
    overlapping and approaching is solved exactly cluster by cluster, and the pair-steps a cluster
    solve could not settle are counted in ``unresolved_contacts`` and flagged. event_capacity: event
    rows kept per chain. keep_floes: return the final per-floe state. threads: on the CPU, groups of
    whole chains run in this many threads at once (default: every core) once there are at least
    10 000 floes per thread; chains are independent, so the tables are the same bits as in one
    thread. visit_every_pair: let the contact passes visit every pair, not only the marked regions
    (slower; the results are the same bits, which the tests check). floes_per_thread: floes each
    kernel thread takes (default 1 on a GPU, 256 on a CPU, where a run amortises Warp's per-thread
    cost); any value gives the same bits, so the GPU's layout is tested on the CPU. cuda_graph: on
    a GPU, capture one step as a CUDA graph and replay it (False launches every kernel of every
    step, so that each kernel can be timed, as ``studies/chain_benchmark.py --profile`` does).
    progress: show a progress bar (tqdm, on stderr) over the steps. profiles: component amplitude
    profiles along x per chain (``setup_chains``); resolve_components: accumulate each sea
    component's share of the power the floes take (both used by ``floewarp.attenuation``).
    energy_flows: book the sea's work on the floes and the drag and mooring losses (the columns
    wave_power_rate, drag_loss_rate, mooring_loss_rate, energy_residual and the attenuation from all
    losses; NaN without); False halves the RK4 kernel's memory traffic when only collisions matter.

    Summary columns per chain (besides the inputs): ``CHAIN_SUMMARY_COLUMNS`` (floewarp.schema):
    collisions and contact events, impacts (merged, per floe per second and per peak period),
    V_col statistics, contact time, energy flows (collisions, drag, moorings, the sea's work),
    attenuation implied by the dissipation, clustering, overlaps, unresolved contacts, status.
    """
    started = time.perf_counter()
    _check_options(dt, contact_rounds, event_capacity, floes_per_thread)
    device = resolve_device(device)
    threads = (os.cpu_count() or 1) if threads is None else threads
    complete = validate_chains(chains)
    spectral_pair = (complete["forcing"] == "pair") & (complete["sea"] == "jonswap") & (complete["components"] > 1)
    if resolve_components and spectral_pair.any():
        raise ValueError(f"resolve_components with forcing 'pair' and sea 'jonswap' in row(s) "
                         f"{_bad(complete, spectral_pair.to_numpy())}: the pair forcing's per-component power books "
                         "are kept for a regular sea only (each component's excitation changes with the neighbours' "
                         "gaps at its own kD, and its drifts are not booked per component)")
    load_kernels(kernels, device)  # before the groups' threads launch into it (Warp's loads take no lock)
    # Threads pay off only when each has enough floes per step to outweigh Python's launch loop.
    if (device.is_cpu and threads > 1 and len(complete) > 1 and complete["floe_count"].sum() >= 10_000 * threads
            and profiles is None):
        return _run_in_threads(chains, floes, str(device), threads, dict(dt=dt, contact_rounds=contact_rounds,
                               event_capacity=event_capacity, keep_floes=keep_floes,
                               visit_every_pair=visit_every_pair, floes_per_thread=floes_per_thread,
                               resolve_components=resolve_components, energy_flows=energy_flows), complete)
    problem = setup_chains(chains, floes, dt, profiles)
    wp = warp()
    sea, layout, state, stats, clock = pack_chains(problem, device, wp, event_capacity, resolve_components)
    schedule = schedule_passes(problem, device, wp, floes_per_thread)
    initial = (state.position.numpy().copy(), state.velocity.numpy().copy(), state.half_extent.numpy().copy())

    commands = step_commands(problem, schedule, (sea, layout, state, stats, clock), dt, contact_rounds,
                             visit_every_pair, energy_flows, device, wp)

    def one_step():
        for command in commands:
            command.launch()

    prepared = time.perf_counter()
    _run_steps(one_step, problem.steps, device, wp, cuda_graph, progress, state, stats, clock, initial)
    finished = time.perf_counter()
    summary, floe_table, events = _chain_tables(problem, state, stats, problem.steps * dt, event_capacity, keep_floes,
                                                final_row=problem.steps % 2, energy_flows=energy_flows)
    timings = {"prepare": prepared - started, "kernel": finished - prepared, "tables": time.perf_counter() - finished,
               "floe_steps": int(problem.counts.sum()) * problem.steps}
    result = ChainResult(summary=summary, floes=floe_table, events=events, timings=timings)
    if resolve_components:
        result.component_power = stats.component_power.numpy()
    return result


def _run_steps(one_step, steps, device, wp, cuda_graph, progress, state, stats, clock, initial):
    """Phase 4: the time loop on the device; on a GPU one step is captured as a CUDA graph (after a
    first step that loads the modules, undone) and replayed."""
    if device.is_cuda and steps > 1 and cuda_graph:
        one_step()  # load modules outside the capture
        wp.synchronize_device(device)
        clock.zero_()
        for name in ("collisions", "contact_events", "impacts", "pair_stamp", "v_col_sum", "dissipated", "contact_impulse",
                     "max_overlap", "in_contact", "floe_contact_steps", "wave_power", "drag_loss", "mooring_loss",
                     "start_energy", "wave_force", "component_power", "v_col_histogram", "unresolved", "event_count"):
            getattr(stats, name).zero_()
        stats.impact_group.fill_(-1.0e300)
        position, velocity, half_extent = initial
        state.position.assign(position)
        state.velocity.assign(velocity)
        state.half_extent.assign(half_extent)
        for name in ("touched", "active_region", "contact_stamp", "cluster_start", "cluster_end", "cluster_region",
                     "free_force"):
            getattr(state, name).zero_()
        with wp.ScopedCapture(device=device) as capture:
            one_step()

        def replay():
            wp.capture_launch(capture.graph)

        _step_loop(replay, steps, progress, wp, device)
    else:
        _step_loop(one_step, steps, progress, wp, device)
    wp.synchronize_device(device)


def _step_loop(step, steps, progress, wp, device):
    """Run ``step`` ``steps`` times; with ``progress``, a bar that syncs the device every 1 % of the run."""
    if not progress:
        for _ in range(steps):
            step()
        return
    every = max(steps // 100, 1)
    with tqdm(total=steps, unit=" steps", unit_scale=steps >= 10_000, dynamic_ncols=True) as bar:
        for index in range(steps):
            step()
            if (index + 1) % every == 0 or index + 1 == steps:
                wp.synchronize_device(device)
                bar.update((index + 1) - bar.n)


def _run_in_threads(chains, floes, device, threads, options, complete):
    """Split the chains into contiguous groups of similar floe counts and run each group in its
    own thread (a Warp CPU launch runs on one core and releases the GIL)."""
    weight = np.cumsum(complete["floe_count"].to_numpy(dtype=float))
    groups = np.minimum((weight - 0.5 * complete["floe_count"].to_numpy()) / weight[-1] * threads, threads - 1).astype(int)
    parts = [np.flatnonzero(groups == g) for g in range(threads) if np.any(groups == g)]

    def run(rows):
        own = chains.iloc[rows]
        own_floes = None if floes is None else floes[floes["chain"].isin(own.index)]
        return simulate_chains(own, own_floes, device, threads=1, **options)

    started = time.perf_counter()
    with ThreadPoolExecutor(len(parts)) as pool:
        results = list(pool.map(run, parts))
    summary = pd.concat([r.summary for r in results]).loc[complete.index]
    floe_table = pd.concat([r.floes for r in results], ignore_index=True)
    events = pd.concat([r.events for r in results], ignore_index=True)
    timings = {"kernel": time.perf_counter() - started, "floe_steps": sum(r.timings["floe_steps"] for r in results),
               "threads": len(parts)}
    return ChainResult(summary=summary, floes=floe_table, events=events, timings=timings)


@dataclass
class _FinalState:
    """What the tables of a chain run are made from: the device arrays copied back once, shape
    (floes,) unless said, and the floes' mechanical energy at the end [J]."""

    position: np.ndarray
    velocity: np.ndarray
    diameter: np.ndarray
    mass: np.ndarray
    half_extent: np.ndarray
    arrays: dict
    end_energy: np.ndarray
    collisions: np.ndarray


def _final_state(problem: ChainProblem, state, stats, final_row: int) -> _FinalState:
    """The device arrays back on the host, the last step's work booked, and each floe's energy at
    the end (kinetic with added mass, and the moored end floes' spring)."""
    complete, counts, offsets = problem.complete, problem.counts, problem.offsets
    rows = state.position.numpy()
    position = rows[final_row]
    velocity = state.velocity.numpy()[final_row]
    diameter = state.diameter.numpy()
    # The work of the last step's force over the last step's displacement (the kernels book each
    # step's at the next step's start).
    last_work = stats.wave_force.numpy() * (position - rows[1 - final_row]) if problem.steps > 1 else 0.0
    arrays = {name: getattr(stats, name).numpy() for name in (
        "collisions", "contact_events", "impacts", "v_col_sum", "dissipated", "contact_impulse", "max_overlap",
        "floe_contact_steps", "wave_power", "drag_loss", "mooring_loss", "start_energy", "v_col_histogram", "event_count",
        "unresolved", "rafting_events", "raft_steps", "raft_stops", "overwash_samples")}
    arrays["wave_power"] = arrays["wave_power"] + arrays["drag_loss"] + last_work
    pair_floes = np.repeat((complete["forcing"] == "pair").to_numpy(), counts)
    arrays["drift_force"] = np.where(pair_floes, state.drift_force.numpy(), np.nan)
    # A floe with no down-wave neighbour (an open chain's last, a lone floe) has no pair of its own.
    has_pair = np.ones(len(pair_floes), dtype=bool)
    for c, (start, n) in enumerate(zip(offsets, counts)):
        if complete["boundary"].iloc[c] != "periodic" or n < 2:
            has_pair[start + n - 1] = False
    arrays["mean_gap"] = np.where(pair_floes & has_pair, state.mean_gap.numpy()[final_row], np.nan)
    moored_end = np.zeros(len(diameter), dtype=bool)
    for c, (start, n) in enumerate(zip(offsets, counts)):
        if complete["boundary"].iloc[c] == "moored":
            moored_end[[start, start + n - 1]] = True
    stiffness = np.repeat(complete["K"].to_numpy(), counts) * moored_end
    rest = state.rest_position.numpy()
    mass = state.mass.numpy()
    inertia = mass * (1 + np.repeat(problem.c_m, counts))
    end_energy = 0.5 * inertia * velocity**2 + 0.5 * stiffness * (position - rest) ** 2
    return _FinalState(position=position, velocity=velocity, diameter=diameter, mass=mass,
                       half_extent=state.half_extent.numpy()[final_row], arrays=arrays, end_energy=end_energy,
                       collisions=arrays["collisions"].astype(np.int64))


#: Bin edges [m/s] of the kernels' V_col histogram: 64 bins, log-spaced over 10⁻⁴–10² m/s.
V_COL_HISTOGRAM_EDGES = 10 ** (-4 + 6 * np.arange(65) / 64)


def _collision_counts(final: _FinalState, own, row, span, n, duration, steps) -> dict:
    """Collisions, contact events and impacts of one chain, per floe per second and per peak period,
    and the fraction of the time its floes spent in contact."""
    arrays = final.arrays
    count = int(final.collisions[own].sum())
    impacts = int(arrays["impacts"][own].sum())
    period = row["tp"] if row["sea"] == "jonswap" else 1.0 / row["frequency"]
    return {"length": span, "collisions": count, "collision_rate_per_floe": count / (n * duration),
            "contact_events": int(arrays["contact_events"][own].sum()), "impacts": impacts,
            "impact_rate_per_floe": impacts / (n * duration), "peak_period": period,
            "impacts_per_floe_per_period": impacts / (n * duration) * period,
            "contact_time_fraction": float(arrays["floe_contact_steps"][own].mean() / max(steps, 1))}


def _v_col_statistics(final: _FinalState, own, histogram: np.ndarray) -> dict:
    """Mean V_col [m/s] of one chain's collisions, and its quantiles from the kernels' histogram
    (each the geometric centre of its bin); NaN without collisions."""
    count = int(final.collisions[own].sum())
    cumulative = np.cumsum(histogram)
    statistics = {"v_col_mean": final.arrays["v_col_sum"][own].sum() / count if count else np.nan}
    for q in (0.05, 0.25, 0.5, 0.75, 0.95):
        if count == 0:
            statistics[f"v_col_q{round(q * 100):02d}"] = np.nan
            continue
        b = int(np.searchsorted(cumulative, q * cumulative[-1]))
        statistics[f"v_col_q{round(q * 100):02d}"] = math.sqrt(V_COL_HISTOGRAM_EDGES[b] * V_COL_HISTOGRAM_EDGES[b + 1])
    return statistics


def _energy_books(final: _FinalState, own, row, components: SeaComponents, area: float, duration: float) -> dict:
    """One chain's energy books over its averaging window, per unit sea-surface area [W/m²]: what
    the collisions dissipated, the drag and moorings took and the sea's work on the floes, their
    closure, and the sea's energy and flux with the attenuation the dissipation implies."""
    arrays = final.arrays
    amplitude, wavenumber, omega, _ = components
    energy = 0.5 * row["water_density"] * row["gravity"] * np.sum(amplitude**2)
    group = group_velocity(omega, wavenumber, row["depth"])
    flux = 0.5 * row["water_density"] * row["gravity"] * np.sum(amplitude**2 * group)
    window = max(duration - max(row["average_start"], 0.0), 1e-300)
    per_area = 1.0 / (window * area)
    rate = arrays["dissipated"][own].sum() * per_area
    wave_power = arrays["wave_power"][own].sum() * per_area
    losses = rate + (arrays["drag_loss"][own].sum() + arrays["mooring_loss"][own].sum()) * per_area
    stored = (final.end_energy[own].sum() - arrays["start_energy"][own].sum()) * per_area
    return {"dissipated_energy": arrays["dissipated"][own].sum(), "dissipation_rate": rate,
            "drag_loss_rate": arrays["drag_loss"][own].sum() * per_area,
            "mooring_loss_rate": arrays["mooring_loss"][own].sum() * per_area,
            "wave_power_rate": wave_power,
            "energy_residual": (wave_power - losses - stored) / max(abs(wave_power), losses, abs(stored), 1e-300),
            "wave_energy": energy, "wave_energy_flux": flux, "attenuation_rate": rate / (2 * flux) if flux > 0 else np.nan,
            "attenuation_rate_all_losses": wave_power / (2 * flux) if flux > 0 else np.nan}


def components_beyond_table(row, components: SeaComponents) -> int:
    """Sea components of a potential-forcing chain past the table's kD (``potential_coefficients``);
    0 under the slope forcing. Uses the chain row's mean diameter."""
    if row.get("forcing", "slope") != "potential":
        return 0
    return int(np.sum(past_table(components.wavenumber, row["diameter"])))


def past_table(wavenumber, diameter) -> np.ndarray:
    """True for the sea components whose kD lies past the hydrodynamic table's last node."""
    return np.asarray(wavenumber) * diameter > shipped_table().ranges()["kD"][1]


def sea_domain(row, components: SeaComponents, beyond_table: int = 0) -> dict:
    """Where one chain's physics holds (``floewarp.validity.physics_domain``): a regular wave by its
    amplitude, a JONSWAP sea by H_s and its peak wavenumber, against the chain's mean diameter;
    ``table_edge`` when ``beyond_table`` of its components lie past its forcing's table (the lone
    disk's kD range under ``"potential"``, the pair table's under ``"pair"``)."""
    peak = int(np.argmax(components.amplitude))
    if row["sea"] == "jonswap":
        amplitude, height = 0.5 * row["hs"], row["hs"]
    else:
        amplitude, height = row["amplitude"], None
    forcing = row.get("forcing", "slope")
    # The pair forcing along a chain takes equal floes (a floes table is refused): one draft ρ_i T / ρ_w.
    carried = forcing == "pair" and bool(pair_interaction_carried(
        components.wavenumber[peak], row["depth"], row["diameter"],
        row["ice_density"] / row["water_density"] * row["thickness"]))
    domain = physics_domain(amplitude, components.wavenumber[peak], row["depth"], row["diameter"], height,
                            slope_forcing=forcing == "slope", pair_carried=carried)
    words = [word for word in str(domain["domain"]).split("|") if word] + (["table_edge"] if beyond_table else [])
    return {"steepness": float(domain["steepness"]), "breaking": bool(domain["breaking"]),
            "d_over_lambda": float(domain["d_over_lambda"]), "domain": join_words(words) if words else ""}


def _rafting_counts(problem: ChainProblem, final: _FinalState, own, row, c: int, n: int) -> dict:
    """One chain's rafting and overwash: rafting events, the share of pair-steps rafted and the
    floes overwashed over the averaging window, and the mean overwashed share of a floe's samples."""
    arrays = final.arrays
    first = int(math.ceil(max(row["average_start"], 0.0) / problem.dt - 1e-9))
    window_steps = max(problem.steps - first, 0)
    stride = int(overwash_stride(problem)[c])
    samples = len(range(first + (-first) % stride, problem.steps, stride)) if window_steps else 0
    pairs = n if row["boundary"] == "periodic" and n >= 2 else n - 1
    overwash = arrays["overwash_samples"][own]
    return {"rafting_events": int(arrays["rafting_events"][own].sum()),
            "raft_time_fraction": float(arrays["raft_steps"][own].sum() / (pairs * window_steps))
            if pairs > 0 and window_steps else np.nan,
            "raft_stops": int(arrays["raft_stops"][own].sum()),
            "overwashed_floes": int(np.count_nonzero(overwash)),
            "overwash_fraction": float(overwash.mean() / samples) if samples else np.nan}


def _status(final: _FinalState, own, unresolved: int, event_count: int, event_capacity: int) -> dict:
    """Unresolved contacts, dropped events and the status words of one chain (``floewarp.status``)."""
    dropped = max(event_count - event_capacity, 0) if event_capacity > 0 else 0
    finite = np.all(np.isfinite(final.position[own])) and np.all(np.isfinite(final.velocity[own]))
    words = [w for w, bad in (("nonfinite", not finite), ("unresolved_contacts", unresolved > 0),
                              ("event_overflow", dropped > 0)) if bad]
    return {"unresolved_contacts": unresolved, "events_dropped": dropped, "status": join_words(words)}


def _chain_tables(problem: ChainProblem, state, stats, duration, event_capacity, keep_floes, final_row, energy_flows=True):
    """Phase 5: the per-chain summary, the per-floe table and the event log from the device arrays.

    Per chain, as named steps: its collision counts, its V_col statistics, its energy books, its
    clustering, and its status words; a failed chain's numbers are NaN."""
    complete, components = problem.complete, problem.components
    counts, offsets, lengths = problem.counts, problem.offsets, problem.lengths
    final = _final_state(problem, state, stats, final_row)
    rows = []
    for c, (label, row) in enumerate(complete.iterrows()):
        start, n = offsets[c], counts[c]
        own = slice(start, start + n)
        x, d, h = final.position[own], final.diameter[own], final.half_extent[own]
        gaps = (x[1:] - h[1:]) - (x[:-1] + h[:-1])
        if row["boundary"] == "periodic" and n >= 2:
            gaps = np.append(gaps, (x[0] + lengths[c] - h[0]) - (x[-1] + h[-1]))
        span = lengths[c] if row["boundary"] == "periodic" else (x[-1] - x[0]) + 0.5 * (d[0] + d[-1])
        amplitude, wavenumber = components[c].amplitude, components[c].wavenumber
        beyond = problem.potential.get(label, {}).get("components_beyond_table", 0)
        rows.append({
            **_collision_counts(final, own, row, span, n, duration, problem.steps),
            **_v_col_statistics(final, own, final.arrays["v_col_histogram"][c]),
            **_energy_books(final, own, row, components[c], span * d.mean(), duration),
            "contact_fraction": float(np.mean(gaps <= 1e-9)) if len(gaps) else np.nan,
            "gap_cv": float(np.std(gaps) / np.mean(gaps)) if len(gaps) and np.mean(gaps) > 0 else np.nan,
            "peak_wavelength": float(2 * np.pi / wavenumber[np.argmax(amplitude)]),
            "max_overlap": float(final.arrays["max_overlap"][own].max()),
            **_rafting_counts(problem, final, own, row, c, n),
            "surge_added_mass": problem.potential.get(label, {}).get("surge_added_mass", np.nan),
            "surge_damping": problem.potential.get(label, {}).get("surge_damping", np.nan),
            "components_beyond_table": beyond,
            **sea_domain(row, components[c], beyond),
            **_status(final, own, int(final.arrays["unresolved"][c]), int(final.arrays["event_count"][c]), event_capacity),
        })
    summary = pd.concat([complete, pd.DataFrame(rows, index=complete.index)], axis=1)
    if not energy_flows:
        for name in ("wave_power_rate", "drag_loss_rate", "mooring_loss_rate", "energy_residual", "attenuation_rate_all_losses"):
            summary[name] = np.nan
    chain_failed = failed(summary["status"])
    if chain_failed.any():
        numeric = [c for c in rows[0] if c != "status" and c not in DOMAIN_COLUMNS]  # the domain is the inputs'
        summary.loc[chain_failed, numeric] = np.nan
    floe_table = _floe_table(problem, final, duration) if keep_floes else pd.DataFrame()
    return summary, floe_table, _event_table(problem, stats, final, event_capacity)


def _floe_table(problem: ChainProblem, final: _FinalState, duration: float) -> pd.DataFrame:
    """One row per floe: its final state, its collisions and impacts, and its energy books over the
    averaging window [W]."""
    complete, counts, arrays = problem.complete, problem.counts, final.arrays
    window = np.repeat([max(duration - max(a, 0.0), 1e-300) for a in complete["average_start"]], counts)
    return pd.DataFrame({
        "chain": np.repeat(np.asarray(complete.index), counts), "index": np.concatenate([np.arange(n) for n in counts]),
        "position": final.position, "velocity": final.velocity, "diameter": final.diameter, "mass": final.mass,
        "collisions": final.collisions, "impacts": arrays["impacts"].astype(np.int64),
        "contact_events": arrays["contact_events"].astype(np.int64),
        "contact_time_fraction": arrays["floe_contact_steps"] / max(problem.steps, 1),
        "contact_force_mean": arrays["contact_impulse"] / window,
        "wave_power": arrays["wave_power"] / window, "drag_loss": arrays["drag_loss"] / window,
        "mooring_loss": arrays["mooring_loss"] / window, "dissipation": arrays["dissipated"] / window,
        "energy_gain": (final.end_energy - arrays["start_energy"]) / window,
        "drift_force": arrays["drift_force"], "mean_gap": arrays["mean_gap"]})


def _event_table(problem: ChainProblem, stats, final: _FinalState, event_capacity: int) -> pd.DataFrame:
    """The logged collisions of every chain (at most ``event_capacity`` each), in time order."""
    events = pd.DataFrame(columns=["chain", "pair", "t", "v_back", "v_front", "v_col"])
    if event_capacity <= 0:
        return events
    frames = []
    times, pairs = stats.event_time.numpy(), stats.event_pair.numpy()
    backs, fronts = stats.event_v_back.numpy(), stats.event_v_front.numpy()
    for c, label in enumerate(problem.complete.index):
        n = min(int(final.arrays["event_count"][c]), event_capacity)
        frames.append(pd.DataFrame({"chain": [label] * n, "pair": pairs[c, :n], "t": times[c, :n],
                                    "v_back": backs[c, :n], "v_front": fronts[c, :n]}))
    events = pd.concat(frames, ignore_index=True)
    events["v_col"] = 0.5 * np.abs(events["v_back"] - events["v_front"])
    return events.sort_values(["chain", "t", "pair"], kind="stable").reset_index(drop=True)
