"""Running a sweep: chunks of cells on every core, on one or several GPUs, or on Dask workers,
each chunk recorded as it finishes, then the cell statistics, the ΔSurge/s0 predictor and the
figures. This module runs simulations; ``statistics`` only reduces their tables."""

from __future__ import annotations

import queue
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
from tqdm import tqdm

from ..cases import INPUT_COLUMNS
from ..device import resolve_device, warp
from ..engine import simulate
from ..figures import write_sweep_figures
from .config import SweepConfig, SweepError, SweepInterrupted, cell_cases, expand_devices, validate_sweep
from .statistics import cell_inputs, cell_statistics
from .store import prepare_output, read_cases, record_chunk, write_cells

#: The columns of a sweep part before the inputs: cell, replicate, the wave in both forms, where its
#: physics holds, and the summary statistics kept per case.
PART_COLUMNS = ["cell", "replicate", "frequency", "wavelength", "a_over_s0", "wavelength_over_D", "wavenumber",
                "steepness", "breaking", "d_over_lambda", "domain", "n_collisions", "f_col", "v_col_mean", "v_col_max",
                "t_first", "regime", "separation_mean", "midpoint_drift", "surge_rao_1", "surge_rao_2", "relative_surge",
                "min_gap", "n_rafting", "rafted", "raft_time_fraction", "max_overlap", "overwash_fraction", "overwash",
                "steps_accepted", "steps_rejected", "status"]


def run_chunk(science: dict, chunk: int, device: str = "cpu", threads: int | None = None) -> pd.DataFrame:
    """Run one chunk and return its per-case table (the unit of work of local and Dask runs):
    every input of each case (the grid's, the fixed and drawn ones, and the defaults), its cell
    and replicate, and its summary statistics."""
    config = SweepConfig(**science)
    first = chunk * config.chunk_cells
    cases = cell_cases(config, first, min(first + config.chunk_cells, config.cell_count))
    summary = simulate(cases, device, config.simulate_options(), threads=threads, progress=False).summary
    summary = summary.rename(columns={"paper_cell": "cell", "paper_replicate": "replicate",
                                      "paper_posterior_row": "posterior_row"})
    inputs = [c for c in INPUT_COLUMNS if c in summary.columns and c not in PART_COLUMNS]
    drawn = ["posterior_row"] if "posterior_row" in summary.columns else []  # uncertain = "posterior"
    return summary[PART_COLUMNS + drawn + inputs]


def _require_dask():
    try:
        import dask.distributed as distributed  # Dask is optional (the dist extra)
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


def _run_on_devices(science: dict, chunks: list[int], devices: list[str]):
    """Run chunks over several devices at once: one host thread per device, each pulling the next
    chunk from a shared queue and launching on its own stream. Yields (chunk, table) as they
    finish; the caller records them, so the manifest is written by one thread."""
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


def run_sweep(config: SweepConfig, resume: bool = False, progress: bool = True, log=print,
              interrupted=None) -> dict:
    """Run (or resume) a sweep and write its tables and figures. Returns
    dict(out=folder, cells=per-cell table, cases=case_count, seconds=..., chunks_run=...).
    ``interrupted``: an event (``threading.Event``) checked after each chunk is recorded; once it
    is set the sweep stops there as on Ctrl-C (``floewarp.cli`` sets it from its SIGINT handler, so
    that a Ctrl-C Python swallows, one that lands in a finalizer, still stops the sweep).

    Phases: check everything (``validate_sweep``: nothing is written if any check fails);
    prepare or reopen the output folder; run the chunks not yet recorded, locally, on several
    devices or on Dask workers, writing each as it finishes; then the cell table, its NetCDF and
    the figures. Ctrl-C raises SweepInterrupted once the chunks finished so far are recorded."""
    validate_sweep(config)
    distributed = _require_dask() if (config.workers or config.scheduler) else None
    started = time.perf_counter()
    out, manifest = prepare_output(config, resume)
    todo = [c for c in range(config.chunk_count) if str(c) not in manifest["chunks"]]
    done_cases = sum(v["rows"] for v in manifest["chunks"].values())
    if manifest["chunks"]:
        log(f"{'resuming' if resume else 'continuing the sweep already in'} {out}: "
            f"{len(manifest['chunks'])}/{config.chunk_count} chunks already done")
    log(f"sweep: {config.cell_count} cells x {config.replicates} replicates = {config.case_count} cases "
        f"in {config.chunk_count} chunks, on {config.device if not (config.workers or config.scheduler) else 'Dask'}")
    bar = tqdm(total=config.case_count, initial=done_cases, unit=" cases", unit_scale=True, dynamic_ncols=True,
               disable=not progress, desc="sweep")

    def record(chunk, table):
        record_chunk(out, manifest, chunk, table)
        bar.update(len(table))
        bar.set_postfix_str(f"chunk {len(manifest['chunks'])}/{config.chunk_count}")
        if interrupted is not None and interrupted.is_set():
            raise KeyboardInterrupt

    try:
        _run_chunks(config, todo, distributed, record)
    except KeyboardInterrupt:
        raise SweepInterrupted(out, len(manifest["chunks"]), config.chunk_count) from None
    finally:
        bar.close()
    cells = finish_sweep(config, out)
    seconds = time.perf_counter() - started
    log(f"done: {config.case_count} cases in {seconds:.1f} s; tables and figures in {out}/")
    outside = int(cells["cases_outside_domain"].sum())
    if outside:
        carried = int(cells["cases_pair_interaction_carried"].sum())
        log(f"  {outside} of {config.case_count} cases are outside their physics (beyond breaking: "
            f"{int(cells['cases_breaking'].sum())}, λ < 3 D under slope sliding: {int(cells['cases_slope_short_wave'].sum())}"
            + (f", the pair table's interaction carried to other floes or water: {carried}" if carried else "")
            + "); the cell table counts them and the maps hatch their cells")
    for name in ("cases/", "cells.parquet", "cells.csv", "cells.nc", "regime_probability.png", "collision_maps.png"):
        if (out / name).exists():
            log(f"  {out / name}")
    return dict(out=out, cells=cells, cases=config.case_count, seconds=seconds, chunks_run=len(todo))


def _run_chunks(config: SweepConfig, todo: list[int], distributed, record) -> None:
    """Run the chunks ``todo`` where the configuration says, calling record(chunk, table) for each."""
    science = config.science()
    if distributed is not None:
        client, cluster = _dask_client(config)
        try:
            futures = [client.submit(run_chunk, science, chunk, config.device, 1, key=f"floewarp-chunk-{config.digest()}-{chunk}")
                       for chunk in todo]
            chunk_of = {future.key: chunk for future, chunk in zip(futures, todo)}
            for future in distributed.as_completed(futures):
                record(chunk_of[future.key], future.result())
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        return
    devices = expand_devices(config.device)
    if len(devices) == 1:
        for chunk in todo:
            record(chunk, run_chunk(science, chunk, devices[0], config.threads))
    else:
        for chunk, table in _run_on_devices(science, todo, devices):
            record(chunk, table)


def finish_sweep(config: SweepConfig, out: Path) -> pd.DataFrame:
    """Per-cell table (with the ΔSurge/s0 predictor), its NetCDF and (unless ``config.figures`` is
    False) the maps of a completed sweep over a_over_s0 × wavelength_over_D."""
    cells = cell_statistics(read_cases(out), cell_inputs(config))
    cells["surge_predictor"] = solitary_surge_predictor(config, cells)
    write_cells(out, cells, config)
    if config.figures and set(config.axes) == {"a_over_s0", "wavelength_over_D"}:
        write_sweep_figures(out, cells, config)
    return cells


def solitary_surge_predictor(config: SweepConfig, cells: pd.DataFrame) -> pd.Series:
    """ΔSurge/s0 of Eq. 4 per cell from the model's own solitary-disk RAO (Sec. II E, Fig. 9b):
    one disk far from the other (s0 = 50 m), c_d = 0, no mooring, at the cell's wave; then
    ΔSurge = 2 a_surge |sin(k (D + s0) / 2)| with the lab s0 (φ2 − φ1 = k (D + s0)).

    NaN where the solitary disk does not surge but drifts (steep waves: its fitted surge RAO falls
    below half its linear value, 1/(1 + c_m) under slope sliding, the three-degree-of-freedom
    surge_rao_linear under the potential forcing), where Eq. 4 does not apply."""
    cases = pd.DataFrame({"amplitude": cells["amplitude"], "wavelength": cells["wavelength"]}, index=cells.index)
    for name in cell_inputs(config):
        cases[name] = cells[name]
    s0 = cases["s0"].to_numpy() if "s0" in cases else INPUT_COLUMNS["s0"].default
    diameter = cases["diameter"].to_numpy() if "diameter" in cases else INPUT_COLUMNS["diameter"].default
    cases = cases.assign(s0=50.0, c_d=0.0, K=0.0, C=0.0)
    device = "cpu" if (config.workers or config.scheduler) else expand_devices(config.device)[0]
    summary = simulate(cases, device=device, threads=config.threads, event_capacity=0).summary
    depth = summary["depth"]
    surge = summary["surge_rao_1"] * summary["amplitude"] / np.tanh(summary["wavenumber"] * depth)
    predictor = 2 * surge * np.abs(np.sin(summary["wavenumber"] * (diameter + s0) / 2)) / s0
    linear = summary["surge_rao_linear"].where(summary["forcing"] == "potential", 1 / (1 + summary["c_m"]))
    surging = summary["surge_rao_1"] >= 0.5 * linear
    return predictor.where(surging)
