"""Sweeps: amplitude–wavelength (or any) grids with seeded Monte-Carlo replicates, chunked,
resumable, on every core, on a GPU, or on Dask workers.

A sweep is a frozen ``SweepConfig``. Its cells are the cartesian product of its axes; each
cell is run ``replicates`` times with the uncertain inputs drawn from a generator seeded by
(seed, cell index), so a case's inputs depend only on the configuration, never on where or
when it runs. Cells are cut into chunks; each finished chunk is written atomically as a
Parquet part and recorded in ``manifest.json``. Running the same configuration into the same
folder again (``--resume`` after a crash says so explicitly) skips the recorded chunks; an
output folder written by a different configuration is refused. After the last chunk the per-cell
statistics table and the figures are written.

Output folder:
    manifest.json                 configuration, its hash, and the finished chunks
    cases/part-NNNNNN.parquet     one row per case (inputs, cell, replicate, summary)
    cells.parquet, cells.csv      per-cell statistics (regime probabilities, f_col, V_col)
    regime_probability.png, collision_maps.png
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from .cases import INPUT_COLUMNS, dimensional_wave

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
AXIS_NAMES = set(INPUT_COLUMNS) | {"a_over_s0", "wavelength_over_D"}
QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)
#: Columns kept per case in the parts (inputs that vary, and the summary statistics).
CASE_COLUMNS = ["cell", "replicate", "frequency", "wavelength", "amplitude", "a_over_s0", "wavelength_over_D",
                "n_collisions", "f_col", "v_col_mean", "v_col_max", "t_first", "regime", "separation_mean",
                "midpoint_drift", "surge_rao_1", "surge_rao_2", "relative_surge", "min_gap", "status"]


class SweepError(ValueError):
    """A sweep that cannot start or continue: bad configuration, unwritable or full output,
    or an output folder that belongs to another configuration."""


@dataclass(frozen=True)
class SweepConfig:
    """Everything that determines a sweep's results (and so its hash), plus where it runs.

    axes: {column: {"start", "stop", "num", "spacing": "linear"|"log"} or {"values": [...]}};
    columns are inputs of ``simulate`` or ``a_over_s0`` / ``wavelength_over_D``.
    fixed: {column: value} held for every case. uncertain: {column: {"low", "high"}} drawn
    uniformly, or {"half_width"} around the fixed or default value. replicates per cell; seed;
    chunk_cells: cells per chunk. simulate: options passed to ``simulate`` (rtol, atol, ...).
    Not hashed (where it runs): out, device, threads, workers, scheduler.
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

    RUN_FIELDS = ("out", "device", "threads", "workers", "scheduler")

    def science(self) -> dict:
        """The part of the configuration that determines the results."""
        return {k: v for k, v in dataclasses.asdict(self).items() if k not in self.RUN_FIELDS}

    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.science(), sort_keys=True).encode()).hexdigest()[:16]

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
        """Raise SweepError for an unknown axis, fixed or uncertain column, or bad counts."""
        if not isinstance(self.replicates, int) or self.replicates < 1:
            raise SweepError(f"replicates = {self.replicates!r} must be a positive integer")
        if not isinstance(self.chunk_cells, int) or self.chunk_cells < 1:
            raise SweepError(f"chunk_cells = {self.chunk_cells!r} must be a positive integer")
        for kind, names in (("axis", self.axes), ("fixed", self.fixed), ("uncertain", self.uncertain)):
            unknown = sorted(set(names) - AXIS_NAMES)
            if unknown:
                raise SweepError(f"unknown {kind} column(s) {unknown}; allowed: {sorted(AXIS_NAMES)}")
        overlap = set(self.axes) & set(self.uncertain) or set(self.axes) & set(self.fixed)
        if overlap:
            raise SweepError(f"column(s) {sorted(overlap)} are both an axis and fixed or uncertain")
        for name, spec in self.axes.items():
            if "values" in spec:
                if len(spec["values"]) == 0:
                    raise SweepError(f"axis '{name}' has no values")
                continue
            missing = {"start", "stop", "num"} - set(spec)
            if missing:
                raise SweepError(f"axis '{name}' needs start, stop and num (missing {sorted(missing)}), or values")
            if int(spec["num"]) < 1:
                raise SweepError(f"axis '{name}': num = {spec['num']} must be at least 1")
            if spec.get("spacing", "linear") not in ("linear", "log"):
                raise SweepError(f"axis '{name}': spacing must be 'linear' or 'log'")
            if spec.get("spacing") == "log" and (spec["start"] <= 0 or spec["stop"] <= 0):
                raise SweepError(f"axis '{name}': a log axis needs positive start and stop")
        for name, spec in self.uncertain.items():
            if "half_width" in spec:
                if spec["half_width"] < 0:
                    raise SweepError(f"uncertain '{name}': half_width must be >= 0")
            elif not {"low", "high"} <= set(spec) or spec["low"] > spec["high"]:
                raise SweepError(f"uncertain '{name}' needs low <= high, or half_width")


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
        columns[name] = np.full(len(rows), float(value))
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


def run_chunk(science: dict, chunk: int, device: str = "cpu", threads: int | None = None) -> pd.DataFrame:
    """Run one chunk and return its per-case table (the unit of work of local and Dask runs)."""
    from .engine import simulate

    config = SweepConfig(**science)
    first = chunk * config.chunk_cells
    cases = cell_cases(config, first, min(first + config.chunk_cells, config.cell_count))
    options = {"event_capacity": 0, **config.simulate}
    summary = simulate(cases, device=device, threads=threads, **options).summary
    summary = summary.rename(columns={"paper_cell": "cell", "paper_replicate": "replicate"})
    extra = [c for c in cases.columns if c not in CASE_COLUMNS and not c.startswith("paper_")
             and c not in ("amplitude", "wavelength")]
    return summary[CASE_COLUMNS + extra]


class Progress:
    """One line of progress on stderr: chunks, cases, cases/s and ETA."""

    def __init__(self, total_cases: int, total_chunks: int, done_cases: int = 0, stream=None, enabled=True):
        self.total_cases, self.total_chunks = total_cases, total_chunks
        self.done_cases, self.done_chunks = done_cases, 0
        self.started_cases = done_cases
        self.started = time.perf_counter()
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = getattr(self.stream, "isatty", lambda: False)()

    def update(self, cases: int, chunks_done: int):
        self.done_cases += cases
        self.done_chunks = chunks_done
        if not self.enabled:
            return
        elapsed = max(time.perf_counter() - self.started, 1e-9)
        rate = (self.done_cases - self.started_cases) / elapsed
        remaining = (self.total_cases - self.done_cases) / rate if rate > 0 else float("inf")
        line = (f"chunk {chunks_done}/{self.total_chunks}  cases {self.done_cases}/{self.total_cases}  "
                f"{rate:,.0f} cases/s  ETA {remaining:,.0f} s")
        self.stream.write(("\r" + line) if self.tty else line + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled and self.tty:
            self.stream.write("\n")


def _atomic_write_bytes(path: Path, data: bytes):
    temporary = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with open(temporary, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, path)
    except OSError as error:
        temporary.unlink(missing_ok=True)
        raise SweepError(f"cannot write {path}: {error.strerror or error}") from error


def _write_part(path: Path, table: pd.DataFrame):
    import io

    buffer = io.BytesIO()
    table.to_parquet(buffer)
    _atomic_write_bytes(path, buffer.getvalue())


def _prepare_output(config: SweepConfig, resume: bool) -> tuple[Path, dict]:
    """Create or reopen the output folder; fail at once if it is unwritable, too full, or
    belongs to another configuration. Returns (folder, manifest)."""
    out = Path(config.out)
    try:
        (out / "cases").mkdir(parents=True, exist_ok=True)
        probe = out / f".write-probe-{os.getpid()}"
        probe.write_bytes(b"floewarp")
        probe.unlink()
    except OSError as error:
        raise SweepError(f"output folder {out} is not writable: {error.strerror or error}") from error
    needed = 400 * config.case_count + 10_000_000  # ~400 B per case in Parquet, plus figures
    free = shutil.disk_usage(out).free
    if free < needed:
        raise SweepError(f"not enough free disk space in {out}: {free / 1e6:.0f} MB free, "
                         f"about {needed / 1e6:.0f} MB needed for {config.case_count} cases")
    path = out / "manifest.json"
    manifest = {"version": 1, "digest": config.digest(), "config": config.science(),
                "chunk_count": config.chunk_count, "case_count": config.case_count, "chunks": {}}
    if path.exists():
        old = json.loads(path.read_text())
        # The same configuration continues (nothing is recomputed that is already written);
        # another configuration never writes into this folder.
        if old.get("digest") != manifest["digest"]:
            changed = sorted(k for k in set(old.get("config", {})) | set(manifest["config"])
                             if old.get("config", {}).get(k) != manifest["config"].get(k))
            raise SweepError(f"cannot {'resume' if resume else 'write'} into {out}: its sweep was made with a different "
                             f"configuration (changed: {', '.join(changed)}); use another --out or the old settings")
        manifest["chunks"] = {k: v for k, v in old["chunks"].items() if (out / "cases" / v["file"]).exists()}
    _atomic_write_bytes(path, json.dumps(manifest, indent=1).encode())
    return out, manifest


def _record(out: Path, manifest: dict, chunk: int, table: pd.DataFrame):
    name = f"part-{chunk:06d}.parquet"
    _write_part(out / "cases" / name, table)
    manifest["chunks"][str(chunk)] = {"file": name, "rows": len(table)}
    _atomic_write_bytes(out / "manifest.json", json.dumps(manifest, indent=1).encode())


def _require_dask():
    try:
        import dask.distributed as distributed
    except ImportError:
        raise SweepError("Dask is not installed: pip install \"floewarp[dist]\" (or pip install \"dask[distributed]\")") from None
    return distributed


def _dask_client(config: SweepConfig):
    distributed = _require_dask()
    Client, LocalCluster = distributed.Client, distributed.LocalCluster
    if config.scheduler:
        return Client(config.scheduler), None
    cluster = LocalCluster(n_workers=config.workers, threads_per_worker=1, processes=True, dashboard_address=None)
    return Client(cluster), cluster


def expand_devices(device: str) -> list[str]:
    """Device list of a sweep: "cpu", "cuda:N", "cuda:all" (every CUDA device of this host) or a
    comma-separated list such as "cuda:0,cuda:1" ("cpu,cpu" shards over CPU threads as fake
    devices, for testing)."""
    if device == "cuda:all":
        from .device import warp

        names = [str(d) for d in warp().get_cuda_devices()]
        if not names:
            raise SweepError("device 'cuda:all': this host has no CUDA device")
        return names
    names = [name.strip() for name in device.split(",") if name.strip()]
    if not names:
        raise SweepError(f"device {device!r} names no device")
    return names


def _run_on_devices(science: dict, chunks: list[int], devices: list[str]):
    """Run chunks over several devices at once: one host thread per device, each pulling the next
    chunk from a shared queue and launching on its own stream. Yields (chunk, table) as they
    finish; the caller records them, so the manifest is written by one thread."""
    import queue
    import threading

    from .device import resolve_device, warp

    for name in devices:
        resolve_device(name)  # refuse an unknown device before any work
    pending: queue.Queue = queue.Queue()
    for chunk in chunks:
        pending.put(chunk)
    finished: queue.Queue = queue.Queue()

    def serve(name):
        wp = warp()
        device = wp.get_device(name)
        stream = wp.Stream(device) if device.is_cuda else None
        try:
            while True:
                try:
                    chunk = pending.get_nowait()
                except queue.Empty:
                    return
                if stream is not None:
                    with wp.ScopedStream(stream):
                        table = run_chunk(science, chunk, name, 1)
                else:
                    table = run_chunk(science, chunk, name, 1)
                finished.put((chunk, table, None))
        except BaseException as error:  # hand the failure to the recording thread
            finished.put((None, None, error))

    threads = [threading.Thread(target=serve, args=(name,), daemon=True) for name in devices]
    for thread in threads:
        thread.start()
    for _ in chunks:
        chunk, table, error = finished.get()
        if error is not None:
            raise error
        yield chunk, table
    for thread in threads:
        thread.join()


def run_sweep(config: SweepConfig, resume: bool = False, progress: bool = True, log=print) -> dict:
    """Run (or resume) a sweep and write its tables and figures. Returns
    dict(out=folder, cells=per-cell table, cases=case_count, seconds=..., chunks_run=...)."""
    config.check()
    distributed = _require_dask() if (config.workers or config.scheduler) else None
    started = time.perf_counter()
    out, manifest = _prepare_output(config, resume)
    todo = [c for c in range(config.chunk_count) if str(c) not in manifest["chunks"]]
    done_cases = sum(v["rows"] for v in manifest["chunks"].values())
    if manifest["chunks"]:
        log(f"{'resuming' if resume else 'continuing the sweep already in'} {out}: "
            f"{len(manifest['chunks'])}/{config.chunk_count} chunks already done")
    log(f"sweep: {config.cell_count} cells x {config.replicates} replicates = {config.case_count} cases "
        f"in {config.chunk_count} chunks, on {config.device if not (config.workers or config.scheduler) else 'Dask'}")
    bar = Progress(config.case_count, config.chunk_count, done_cases, enabled=progress)
    science = config.science()
    if config.workers or config.scheduler:
        as_completed = distributed.as_completed
        client, cluster = _dask_client(config)
        try:
            futures = [client.submit(run_chunk, science, chunk, config.device, 1, key=f"floewarp-chunk-{config.digest()}-{chunk}")
                       for chunk in todo]
            chunk_of = {future.key: chunk for future, chunk in zip(futures, todo)}
            for future in as_completed(futures):
                table = future.result()
                _record(out, manifest, chunk_of[future.key], table)
                bar.update(len(table), len(manifest["chunks"]))
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    else:
        devices = expand_devices(config.device)
        if len(devices) == 1:
            for chunk in todo:
                table = run_chunk(science, chunk, devices[0], config.threads)
                _record(out, manifest, chunk, table)
                bar.update(len(table), len(manifest["chunks"]))
        else:
            for chunk, table in _run_on_devices(science, todo, devices):
                _record(out, manifest, chunk, table)
                bar.update(len(table), len(manifest["chunks"]))
    bar.close()
    cells = finish_sweep(config, out)
    seconds = time.perf_counter() - started
    log(f"done: {config.case_count} cases in {seconds:.1f} s; tables and figures in {out}/")
    for name in ("cases/", "cells.parquet", "cells.csv", "regime_probability.png", "collision_maps.png"):
        log(f"  {out / name}")
    return dict(out=out, cells=cells, cases=config.case_count, seconds=seconds, chunks_run=len(todo))


def read_cases(out) -> pd.DataFrame:
    """All per-case rows of a finished (or partial) sweep, in case order."""
    out = Path(out)
    manifest = json.loads((out / "manifest.json").read_text())
    parts = [pd.read_parquet(out / "cases" / manifest["chunks"][key]["file"])
             for key in sorted(manifest["chunks"], key=int)]
    return pd.concat(parts).sort_index() if parts else pd.DataFrame()


def cell_statistics(cases: pd.DataFrame, cell_inputs=()) -> pd.DataFrame:
    """Per-cell statistics: p_I, p_II, p_III (fractions of replicates in each regime), p_failed,
    n_collisions_mean, f_col and v_col_mean: mean, std and quantiles q05..q95 over the replicates
    (V_col over replicates with collisions). ``cell_inputs``: further input columns that are
    constant within a cell (the sweep's other axes and fixed values), copied to the table."""
    ok = cases[cases["regime"].notna()]
    grouped = ok.groupby("cell")
    table = pd.DataFrame(index=pd.Index(np.sort(cases["cell"].unique()), name="cell"))
    first = cases.groupby("cell").first()
    for column in ("a_over_s0", "wavelength_over_D", "frequency", "wavelength", "amplitude", *cell_inputs):
        table[column] = first[column]
    counts = cases.groupby("cell").size()
    table["replicates"] = counts
    for regime in ("I", "II", "III"):
        table[f"p_{regime}"] = (ok["regime"] == regime).groupby(ok["cell"]).sum().reindex(table.index, fill_value=0) / counts
    table["p_failed"] = 1 - grouped.size().reindex(table.index, fill_value=0) / counts
    table["n_collisions_mean"] = grouped["n_collisions"].mean()
    for column in ("f_col", "v_col_mean"):
        values = ok.groupby("cell")[column]
        table[f"{column}_mean"] = values.mean()
        table[f"{column}_std"] = values.std()
        for q in QUANTILES:
            table[f"{column}_q{round(q * 100):02d}"] = values.quantile(q)
    table["relative_surge_mean"] = grouped["relative_surge"].mean()
    return table


def solitary_surge_predictor(config: SweepConfig, cells: pd.DataFrame) -> pd.Series:
    """ΔSurge/s0 of Eq. 4 per cell from the model's own solitary-disk RAO (Sec. II E, Fig. 9b):
    one disk far from the other (s0 = 50 m), c_d = 0, no mooring, at the cell's wave; then
    ΔSurge = 2 a_surge |sin(k (D + s0) / 2)| with the lab s0 (φ2 − φ1 = k (D + s0))."""
    from .engine import simulate

    cases = pd.DataFrame({"amplitude": cells["amplitude"], "wavelength": cells["wavelength"]}, index=cells.index)
    for name in _cell_inputs(config):
        cases[name] = cells[name]
    s0 = cases["s0"].to_numpy() if "s0" in cases else INPUT_COLUMNS["s0"].default
    diameter = cases["diameter"].to_numpy() if "diameter" in cases else INPUT_COLUMNS["diameter"].default
    cases = cases.assign(s0=50.0, c_d=0.0, K=0.0, C=0.0)
    device = "cpu" if (config.workers or config.scheduler) else expand_devices(config.device)[0]
    summary = simulate(cases, device=device, threads=config.threads, event_capacity=0).summary
    depth = summary["depth"]
    surge = summary["surge_rao_1"] * summary["amplitude"] / np.tanh(summary["wavenumber"] * depth)
    return 2 * surge * np.abs(np.sin(summary["wavenumber"] * (diameter + s0) / 2)) / s0


def _cell_inputs(config: SweepConfig) -> list[str]:
    """Input columns constant within a cell other than the wave itself: axes and fixed values."""
    wave = {"frequency", "wavelength", "amplitude", "a_over_s0", "wavelength_over_D"}
    return [name for name in list(config.axes) + list(config.fixed) if name in INPUT_COLUMNS and name not in wave]


def finish_sweep(config: SweepConfig, out: Path) -> pd.DataFrame:
    """Per-cell table (with the ΔSurge/s0 predictor) and figures of a completed sweep."""
    cells = cell_statistics(read_cases(out), _cell_inputs(config))
    cells["surge_predictor"] = solitary_surge_predictor(config, cells)
    import io

    for suffix in ("parquet", "csv"):
        buffer = io.BytesIO()
        cells.to_parquet(buffer) if suffix == "parquet" else buffer.write(cells.to_csv().encode())
        _atomic_write_bytes(out / f"cells.{suffix}", buffer.getvalue())
    if set(config.axes) == {"a_over_s0", "wavelength_over_D"}:
        from .figures import write_sweep_figures

        write_sweep_figures(out, cells, config)
    return cells
