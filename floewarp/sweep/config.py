"""Sweep configuration: what determines a sweep's results, its checks, and its cases.

A sweep is a frozen ``SweepConfig``. Its cells are the cartesian product of its axes; each cell
is run ``replicates`` times with the uncertain inputs drawn from a generator seeded by
(seed, cell index), so a case's inputs depend only on the configuration, never on where or when
it runs. ``validate_sweep`` checks everything (structure, names, values, simulate options,
devices, the generated cases and their step budget) before anything is written.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from ..calibration import CALIBRATED_COLUMNS, NAMES, inputs_from_parameters, shipped_posterior
from ..cases import AUTO, INPUT_COLUMNS, boolean_flag, dimensional_wave, validate_cases, wave_quantities
from ..device import resolve_device, warp
from ..engine import check_cases, potential_forcing
from ..options import SimulateOptions

try:
    import tomllib
except ImportError:  # Python 3.10: the same parser as the tomli package
    import tomli as tomllib

#: Uncertain inputs the paper reports or does not print, and their default spreads:
#: K ± 0.05 N/m and C ± 0.1 N s/m (Sec. III A), phase uniform on [0, 2π), and the envelope
#: t_s in [1, 4] s and β in [1.5, 2.5] around the catalogue's t_s = 2 s, β = 2.
DEFAULT_UNCERTAIN = {
    "K": {"half_width": 0.05},
    "C": {"half_width": 0.1},
    "phase": {"low": 0.0, "high": 2 * math.pi},
    "t_s": {"low": 1.0, "high": 4.0},
    "beta": {"low": 1.5, "high": 2.5},
}
DEFAULT_AXES = {
    "a_over_s0": {"start": 0.1, "stop": 3.0, "num": 64},
    "wavelength_over_D": {"start": 1.5, "stop": 15.0, "num": 64, "spacing": "log"},
}
#: Dimensionless axes: (unit, meaning) and the dimensional column each becomes.
DIMENSIONLESS_AXES = {
    "a_over_s0": ("-", "steady wave amplitude over the initial gap, a_m / s0", "amplitude"),
    "wavelength_over_D": ("-", "wavelength over disk diameter, λ / D", "wavelength"),
}
AXIS_NAMES = set(INPUT_COLUMNS) | set(DIMENSIONLESS_AXES)
TOML_TABLES = ("sweep", "axes", "fixed", "uncertain", "simulate")
POSTERIOR = "posterior"
"""``uncertain = "posterior"``: draw the unmeasured inputs from the calibration posterior."""
#: Cases validated at a time by ``validate_sweep`` (bounded memory for huge sweeps).
VALIDATION_BATCH = 1 << 18
#: What a sweep's chunks simulate with before its [simulate] table: no event table (a sweep keeps
#: the per-case statistics only, so memory stays bounded by the chunk).
SWEEP_OPTIONS = SimulateOptions(event_capacity=0)


class SweepError(ValueError):
    """A sweep that cannot start or continue: bad configuration, unwritable or full output,
    or an output folder that belongs to another configuration."""


class SweepInterrupted(SweepError):
    """A sweep stopped by Ctrl-C (SIGINT); the chunks finished before it are on disk."""

    def __init__(self, out, done: int, total: int):
        self.out, self.done, self.total = out, done, total
        super().__init__(f"interrupted after {done} of {total} chunks; the finished chunks are in {out}")


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool) and math.isfinite(value)


def _is_integer(value) -> bool:
    return isinstance(value, (int, np.integer)) and not isinstance(value, bool)


@dataclass(frozen=True)
class SweepConfig:
    """Everything that determines a sweep's results (and so its hash), plus where it runs.

    axes: {column: {"start", "stop", "num", "spacing": "linear"|"log"} or {"values": [...]}};
    columns are inputs of ``simulate`` or ``a_over_s0`` / ``wavelength_over_D``.
    fixed: {column: value} held for every case. uncertain: {column: {"low", "high"}} drawn
    uniformly, or {"half_width"} around the fixed or default value; or "posterior": each
    replicate's unmeasured inputs (floewarp.calibration.CALIBRATED_COLUMNS, except axes and fixed
    columns) from a draw of the shipped calibration posterior. replicates per cell; seed;
    chunk_cells: cells per chunk. simulate: options passed to ``simulate`` (rtol, atol, ...).
    Not hashed (where it runs and what else it writes): out, device, threads, workers, scheduler,
    and figures (False: the tables and the NetCDF only, no PNG maps).
    """

    axes: dict = field(default_factory=lambda: json.loads(json.dumps(DEFAULT_AXES)))
    fixed: dict = field(default_factory=dict)
    uncertain: dict = field(default_factory=lambda: json.loads(json.dumps(DEFAULT_UNCERTAIN)))
    replicates: int = 8
    seed: int = 0
    chunk_cells: int = 128
    simulate: dict = field(default_factory=dict)
    out: str = "floewarp-output/sweep"
    device: str = "cpu"
    threads: int | None = None
    workers: int | None = None
    scheduler: str | None = None
    figures: bool = True

    RUN_FIELDS = ("out", "device", "threads", "workers", "scheduler", "figures")

    def science(self) -> dict:
        """The part of the configuration that determines the results."""
        return {k: v for k, v in dataclasses.asdict(self).items() if k not in self.RUN_FIELDS}

    def forcing(self) -> str:
        """The surge model of the sweep's cases: its fixed ``forcing``, else the default slope."""
        return str(self.fixed.get("forcing", INPUT_COLUMNS["forcing"].default))

    def digest(self) -> str:
        """Hash of ``science()``; with uncertain = "posterior", of the shipped posterior too (another
        calibration is another sweep, and must not resume this one)."""
        science = self.science()
        if self.uncertain == POSTERIOR:
            values = pd.util.hash_pandas_object(shipped_posterior(self.forcing()), index=False).to_numpy()
            science["posterior"] = hashlib.sha256(values.tobytes()).hexdigest()[:16]
        return hashlib.sha256(json.dumps(science, sort_keys=True).encode()).hexdigest()[:16]

    def axis_values(self) -> dict[str, np.ndarray]:
        values = {}
        for name, spec in self.axes.items():
            if "values" in spec:
                values[name] = np.asarray(spec["values"], dtype=np.float64)
            elif spec.get("spacing", "linear") == "log":
                values[name] = np.geomspace(spec["start"], spec["stop"], int(spec["num"]))
            else:
                values[name] = np.linspace(spec["start"], spec["stop"], int(spec["num"]))
        return values

    @property
    def cell_count(self) -> int:
        return int(np.prod([len(v) for v in self.axis_values().values()])) if self.axes else 1

    @property
    def case_count(self) -> int:
        return self.cell_count * self.replicates

    @property
    def chunk_count(self) -> int:
        return math.ceil(self.cell_count / self.chunk_cells)

    def check(self) -> None:
        """Raise SweepError for an unknown axis, fixed or uncertain column, a malformed axis or
        range, a value outside its column's range, or bad counts (structure only: no cases built)."""
        for name in ("replicates", "chunk_cells"):
            value = getattr(self, name)
            if not _is_integer(value) or value < 1:
                raise SweepError(f"{name} = {value!r} must be a positive integer")
        if not isinstance(self.figures, (bool, np.bool_)):
            raise SweepError(f"figures = {self.figures!r} must be true or false")
        if not _is_integer(self.seed) or self.seed < 0:
            raise SweepError(f"seed = {self.seed!r} must be a non-negative integer")
        for name in ("threads", "workers"):
            value = getattr(self, name)
            if value is not None and (not _is_integer(value) or value < 1):
                raise SweepError(f"{name} = {value!r} must be a positive integer")
        if self.uncertain == POSTERIOR:
            try:  # it must load: a broken install fails here, before anything is written
                shipped_posterior(self.forcing())
            except ValueError as error:
                raise SweepError(f"uncertain = \"posterior\": {error}") from None
        for kind, names in (("axis", self.axes), ("fixed", self.fixed),
                            ("uncertain", {} if self.uncertain == POSTERIOR else self.uncertain)):
            if not isinstance(names, dict):
                raise SweepError(f"the {kind} settings must be a table of column = ..., got {names!r}")
            unknown = sorted(set(names) - AXIS_NAMES)
            if unknown:
                raise SweepError(f"unknown {kind} column(s) {unknown}; allowed: {sorted(AXIS_NAMES)}")
        drawn = set() if self.uncertain == POSTERIOR else set(self.uncertain)
        overlap = set(self.axes) & drawn or set(self.axes) & set(self.fixed)
        if overlap:
            raise SweepError(f"column(s) {sorted(overlap)} are both an axis and fixed or uncertain")
        for name, spec in self.axes.items():
            self._check_axis(name, spec)
        for name, value in self.fixed.items():
            column = INPUT_COLUMNS.get(name)
            if column is not None and column.choices:
                if value not in column.choices:
                    raise SweepError(f"fixed '{name}' = {value!r}; allowed: {column.describe_range()}")
                continue
            if name == "M_d" and value == AUTO:
                continue  # the table's mean drift (checked with the cases, before anything runs)
            if column is not None and column.boolean:
                if boolean_flag(value) is None:
                    raise SweepError(f"fixed '{name}' = {value!r}; allowed: true or false")
                continue
            if not _is_number(value):
                raise SweepError(f"fixed '{name}' = {value!r} is not a number")
            _check_value(f"fixed '{name}'", name, np.array([float(value)]))
        for name, spec in ({} if self.uncertain == POSTERIOR else self.uncertain).items():
            if not isinstance(spec, dict):
                raise SweepError(f"uncertain '{name}' must be {{low = ..., high = ...}} or {{half_width = ...}}, got {spec!r}")
            if "half_width" in spec:
                if set(spec) != {"half_width"} or not _is_number(spec["half_width"]) or spec["half_width"] < 0:
                    raise SweepError(f"uncertain '{name}': half_width must be a number >= 0 (and nothing else), got {spec}")
            elif set(spec) != {"low", "high"} or not (_is_number(spec["low"]) and _is_number(spec["high"])) \
                    or spec["low"] > spec["high"]:
                raise SweepError(f"uncertain '{name}' needs numbers low <= high, or half_width; got {spec}")
            else:
                _check_value(f"uncertain '{name}'", name, np.array([spec["low"], spec["high"]], dtype=float))
        self.simulate_options()

    def simulate_options(self) -> SimulateOptions:
        """The options each chunk's ``simulate`` runs with: the defaults, no event table (a sweep
        keeps none), changed by the ``[simulate]`` table; SweepError naming a bad one."""
        if not isinstance(self.simulate, dict):
            raise SweepError(f"the simulate options must be a table, got {self.simulate!r}")
        not_here = sorted(set(self.simulate) & {"trajectories", "device", "threads", "cases", "progress"})
        if not_here:
            raise SweepError(f"[simulate] option(s) {not_here} are not sweep options; use the sweep's own device/threads")
        try:
            return SimulateOptions.from_mapping(self.simulate, SWEEP_OPTIONS)
        except ValueError as error:
            raise SweepError(f"[simulate]: {error}") from None

    @staticmethod
    def _check_axis(name, spec):
        if not isinstance(spec, dict):
            raise SweepError(f"axis '{name}' must be {{start, stop, num[, spacing]}} or {{values = [...]}}, got {spec!r}")
        if "values" in spec:
            values = spec["values"]
            if set(spec) != {"values"}:
                raise SweepError(f"axis '{name}': give values alone, or start/stop/num; got {sorted(spec)}")
            if not isinstance(values, (list, tuple)) or len(values) == 0:
                raise SweepError(f"axis '{name}' has no values")
            if not all(_is_number(v) for v in values):
                raise SweepError(f"axis '{name}': values {list(values)} are not all numbers")
            if len(set(values)) != len(values):
                raise SweepError(f"axis '{name}': values {list(values)} repeat")
            _check_value(f"axis '{name}'", name, np.asarray(values, dtype=float))
            return
        missing = {"start", "stop", "num"} - set(spec)
        if missing:
            raise SweepError(f"axis '{name}' needs start, stop and num (missing {sorted(missing)}), or values")
        unknown = set(spec) - {"start", "stop", "num", "spacing"}
        if unknown:
            raise SweepError(f"axis '{name}': unknown key(s) {sorted(unknown)}; allowed start, stop, num, spacing")
        if not (_is_number(spec["start"]) and _is_number(spec["stop"])):
            raise SweepError(f"axis '{name}': start and stop must be numbers, got {spec['start']!r}, {spec['stop']!r}")
        if not _is_integer(spec["num"]) or spec["num"] < 1:
            raise SweepError(f"axis '{name}': num = {spec['num']!r} must be a whole number of at least 1")
        if spec.get("spacing", "linear") not in ("linear", "log"):
            raise SweepError(f"axis '{name}': spacing must be 'linear' or 'log'")
        if spec.get("spacing") == "log" and (spec["start"] <= 0 or spec["stop"] <= 0):
            raise SweepError(f"axis '{name}': a log axis needs positive start and stop")
        _check_value(f"axis '{name}'", name, np.array([spec["start"], spec["stop"]], dtype=float))


def _check_value(where: str, name: str, values: np.ndarray) -> None:
    """SweepError if ``values`` of input column (or dimensionless axis) ``name`` are out of range,
    naming the column as the user gave it (before any conversion to dimensional inputs)."""
    if name in DIMENSIONLESS_AXES:
        bad = values <= 0 if name == "wavelength_over_D" else values < 0
        allowed = "(0, inf)" if name == "wavelength_over_D" else "[0, inf)"
    else:
        column = INPUT_COLUMNS[name]
        bad = column.out_of_range(values)
        allowed = f"{column.describe_range()} {column.unit}"
    if bad.any():
        raise SweepError(f"{where}: {values[bad].tolist()} out of range for column '{name}'; allowed {allowed}")


def load_toml(path) -> dict:
    """The settings of a sweep TOML file ([sweep], [axes], [fixed], [uncertain], [simulate]), as
    keyword arguments of SweepConfig; SweepError naming the file for anything unreadable or unknown."""
    path = Path(path)
    try:
        document = tomllib.loads(path.read_text())
    except FileNotFoundError:
        raise SweepError(f"cannot read {path}: no such file") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise SweepError(f"cannot read {path}: {error}") from None
    unknown = set(document) - set(TOML_TABLES)
    if unknown:
        raise SweepError(f"{path}: unknown table(s) {sorted(unknown)}; use " + ", ".join(f"[{t}]" for t in TOML_TABLES))
    settings = dict(document.get("sweep", {}))
    known = {f.name for f in dataclasses.fields(SweepConfig)} - set(TOML_TABLES)
    bad = set(settings) - known
    if bad:
        raise SweepError(f"{path}: unknown setting(s) {sorted(bad)} in [sweep]; allowed: {sorted(known)}")
    for table in ("axes", "fixed", "uncertain", "simulate"):
        if table in document:
            settings[table] = document[table]
    return settings


def cell_cases(config: SweepConfig, first_cell: int, stop_cell: int) -> pd.DataFrame:
    """The cases of cells [first_cell, stop_cell): one row per (cell, replicate), indexed by the
    global case number cell × replicates + replicate; columns: inputs for ``simulate`` plus
    ``paper_cell`` and ``paper_replicate`` (carried through)."""
    axes = config.axis_values()
    shape = [len(v) for v in axes.values()]
    cells = np.arange(first_cell, stop_cell)
    replicates = config.replicates
    rows = np.repeat(cells, replicates)
    replicate = np.tile(np.arange(replicates), len(cells))
    columns: dict[str, np.ndarray] = {}
    if axes:
        multi = np.unravel_index(rows, shape)
        for (name, values), index in zip(axes.items(), multi):
            columns[name] = values[index]
    for name, value in config.fixed.items():
        # Words (forcing = "potential", M_d = "auto") stay words; everything else is a number.
        columns[name] = np.full(len(rows), value, dtype=object) if isinstance(value, str) else np.full(len(rows), float(value))
    if config.uncertain == POSTERIOR:
        return _posterior_cases(config, cells, rows, replicate, columns)
    draws = np.empty((len(cells), replicates, len(config.uncertain)))
    for i, cell in enumerate(cells):
        draws[i] = np.random.default_rng([config.seed, int(cell)]).random((replicates, len(config.uncertain)))
    draws = draws.reshape(len(rows), len(config.uncertain))
    for j, (name, spec) in enumerate(config.uncertain.items()):
        if "half_width" in spec:
            centre = columns.get(name, np.full(len(rows), config.fixed.get(name, INPUT_COLUMNS[name].default)))
            low, high = centre - spec["half_width"], centre + spec["half_width"]
        else:
            low, high = spec["low"], spec["high"]
        columns[name] = low + (high - low) * draws[:, j]
    frame = dimensional_wave(pd.DataFrame(columns, index=pd.Index(rows * replicates + replicate, name="case")))
    frame["paper_cell"] = rows
    frame["paper_replicate"] = replicate
    return frame


def _posterior_cases(config, cells, rows, replicate, columns):
    """cell_cases with each replicate's unmeasured inputs from a posterior draw, by weight, from a
    generator seeded by (seed, cell) as the uniform draws are."""
    posterior = shipped_posterior(config.forcing())  # the calibration of the sweep's own forcing
    weights = posterior["weight"].to_numpy() / posterior["weight"].sum()
    picks = np.concatenate([np.random.default_rng([config.seed, int(cell)]).choice(len(posterior), config.replicates, p=weights)
                            for cell in cells]) if len(cells) else np.zeros(0, dtype=int)
    frame = dimensional_wave(pd.DataFrame(columns, index=pd.Index(rows * config.replicates + replicate, name="case")))
    complete = validate_cases(frame)
    waves = wave_quantities(complete)
    filled = inputs_from_parameters(posterior.iloc[picks][list(NAMES)].reset_index(drop=True), waves["frequency"],
                                    complete["amplitude"].to_numpy(), waves["wavelength"] / complete["diameter"].to_numpy())
    for name in CALIBRATED_COLUMNS:
        if name not in frame.columns:
            frame[name] = filled[name].to_numpy()
    frame["paper_cell"] = rows
    frame["paper_replicate"] = replicate
    frame["paper_posterior_row"] = picks
    return frame


def expand_devices(device: str) -> list[str]:
    """The device list of a sweep's ``device`` setting: "cpu", "cuda:N", "cuda:all" (every CUDA
    device of this host) or a comma-separated list such as "cuda:0,cuda:1" ("cpu,cpu" shards over
    CPU threads as fake devices, for testing)."""
    if device == "cuda:all":
        names = [str(d) for d in warp().get_cuda_devices()]
        if not names:
            raise SweepError("device 'cuda:all': this host has no CUDA device")
        return names
    names = [name.strip() for name in device.split(",") if name.strip()]
    if not names:
        raise SweepError(f"device {device!r} names no device")
    return names


def validate_sweep(config: SweepConfig) -> None:
    """Every check of a sweep, before anything is written: the configuration's structure and
    values (``SweepConfig.check``, the [simulate] options among them), its devices, and every case
    it will run (``floewarp.engine.check_cases``: the cases table and the step budget of
    ``simulate``, and the potential forcing's table range), built in batches. SweepError names
    what is wrong."""
    config.check()
    if not (config.workers or config.scheduler):
        for name in expand_devices(config.device):
            try:
                resolve_device(name)
            except ValueError as error:
                raise SweepError(str(error)) from None
    options = config.simulate_options()
    batch_cells = max(1, VALIDATION_BATCH // config.replicates)
    for first in range(0, config.cell_count, batch_cells):
        try:
            complete, waves, _ = check_cases(cell_cases(config, first, min(first + batch_cells, config.cell_count)), options)
            potential_forcing(complete, waves)  # a potential case outside the hydrodynamic table
        except ValueError as error:
            raise SweepError(f"the sweep's cases: {error}") from None
