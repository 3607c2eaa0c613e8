"""Sweeps: deterministic replicates, statistics, atomic parts, resume after SIGKILL, refusal of
changed configurations and unwritable or full outputs, Dask workers, configuration files."""

import argparse
import json
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.cli import main
from floewarp.commands.sweep import sweep_config
from floewarp.sweep import SweepConfig, SweepError, cell_cases, read_cases, run_sweep


def small(tmp_path, name="sweep", **changes):
    settings = dict(axes={"a_over_s0": {"start": 0.3, "stop": 2.0, "num": 6},
                          "wavelength_over_D": {"start": 2.0, "stop": 8.0, "num": 4, "spacing": "log"}},
                    replicates=2, chunk_cells=5, out=str(tmp_path / name), simulate={"max_step_periods": 0.125},
                    figures=False)  # the maps are drawn (and checked) where a test asks for them
    settings.update(changes)
    return SweepConfig(**settings)


def quiet(*_):
    pass


def test_replicate_inputs_depend_only_on_the_configuration():
    """A case's Monte-Carlo inputs depend on (seed, cell), not on how cells are chunked; the
    uniform draws stay inside their ranges (K ± 0.05, C ± 0.1, phase in [0, 2π))."""
    config = SweepConfig(replicates=4)
    whole = cell_cases(config, 0, 64)
    pieces = pd.concat([cell_cases(config, 0, 10), cell_cases(config, 10, 64)])
    pd.testing.assert_frame_equal(whole, pieces)
    assert whole["K"].between(0.27, 0.37).all() and whole["C"].between(0.4, 0.6).all()
    assert whole["phase"].between(0, 2 * np.pi).all()
    other = cell_cases(SweepConfig(replicates=4, seed=1), 0, 64)
    assert not np.allclose(other["phase"], whole["phase"])


def test_each_cell_draws_its_own_replicates():
    """Monte-Carlo replicates are independent between cells: no two cells of a sweep draw the same
    inputs (every one of the 64 × 4 phases is distinct, and the per-cell draws of neighbouring
    cells are uncorrelated: |r| < 0.2 over 63 pairs of cells), while cell c alone, drawn again or
    inside another range of cells, gets the same bits for the same seed."""
    config = SweepConfig(replicates=4)
    whole = cell_cases(config, 0, 64)
    phases = whole["phase"].to_numpy().reshape(64, 4)
    assert len(np.unique(phases)) == phases.size
    for name in ("phase", "K", "t_s"):
        draws = whole[name].to_numpy().reshape(64, 4)
        correlation = np.corrcoef(draws[:-1].ravel(), draws[1:].ravel())[0, 1]
        assert abs(correlation) < 0.2, (name, correlation)
    for cell in (0, 17, 63):
        alone = cell_cases(config, cell, cell + 1)
        pd.testing.assert_frame_equal(alone, whole.loc[alone.index])
        pd.testing.assert_frame_equal(alone, cell_cases(config, cell, cell + 1))


def test_sweep_tables_match_direct_simulation(tmp_path):
    """Each per-case row equals a direct simulate() of the same inputs, and the per-cell regime
    probabilities are the replicate fractions."""
    config = small(tmp_path, figures=True)
    result = run_sweep(config, progress=False, log=quiet)
    cases = read_cases(config.out)
    assert len(cases) == config.case_count == 48
    direct = floewarp.simulate(cell_cases(config, 0, config.cell_count), max_step_periods=0.125, event_capacity=0).summary
    np.testing.assert_array_equal(cases["n_collisions"], direct["n_collisions"])
    np.testing.assert_array_equal(cases["f_col"], direct["f_col"])
    cells = result["cells"]
    for cell, own in cases.groupby("cell"):
        counts = own["n_collisions"].to_numpy()
        failed = own["status"].str.contains("nonfinite|max_steps|step_underflow").to_numpy()
        assert cells.loc[cell, "p_I"] == np.mean((counts == 0) & ~failed)
        assert cells.loc[cell, "p_III"] == np.mean((counts >= 1) & (counts <= 3) & ~failed)
        assert cells.loc[cell, "p_II"] == np.mean((counts > 3) & ~failed)
        assert cells.loc[cell, "p_failed"] == np.mean(failed)
    for name in ("cells.parquet", "cells.csv", "regime_probability.png", "collision_maps.png"):
        assert (tmp_path / "sweep" / name).exists()
    # The ΔSurge/s0 predictor (Eq. 4) in its linear limit: slope sliding without drag or mooring
    # gives a_surge = a / ((1 + c_m) tanh kh), so ΔSurge/s0 = 2 a_surge |sin(k (D + s0) / 2)| / s0;
    # within 3 % where the waves are gentle (a k < 0.05).
    k = 2 * np.pi / cells["wavelength"]
    linear = 2 * cells["amplitude"] / (1.1 * np.tanh(k * 0.83)) * np.abs(np.sin(k * 0.42 / 2)) / 0.02
    gentle = cells["amplitude"] * k < 0.05
    assert gentle.sum() >= 5
    np.testing.assert_allclose(cells.loc[gentle, "surge_predictor"], linear[gentle], rtol=0.03)


def test_chunking_does_not_change_results(tmp_path):
    """Different chunk sizes give the same per-case table, bit for bit."""
    a = read_cases(run_sweep(small(tmp_path, "a", chunk_cells=3), progress=False, log=quiet)["out"])
    b = read_cases(run_sweep(small(tmp_path, "b", chunk_cells=24), progress=False, log=quiet)["out"])
    pd.testing.assert_frame_equal(a, b)


def test_resume_after_sigkill_equals_uninterrupted_run(tmp_path):
    """A real `floewarp sweep` killed with SIGKILL mid-run and resumed with --resume ends with the
    same per-case and per-cell tables as an uninterrupted run."""
    out = tmp_path / "killed"
    args = [sys.executable, "-m", "floewarp.cli", "sweep", "--out", str(out), "--axis", "a_over_s0=0.3:2.0:24",
            "--axis", "wavelength_over_D=2:8:4:log", "--replicates", "2", "--chunk-cells", "2", "--quiet",
            "--threads", "1", "--no-figures"]
    # From another folder, so that the installed package (not the source tree) is imported.
    process = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, cwd=tmp_path)
    manifest = out / "manifest.json"
    deadline = time.time() + 120
    done = 0
    while time.time() < deadline and process.poll() is None:
        if manifest.exists():
            try:
                done = len(json.loads(manifest.read_text())["chunks"])
            except (json.JSONDecodeError, KeyError):
                done = 0
            if done >= 5:
                break
        time.sleep(0.02)
    exited = process.poll()
    process.send_signal(signal.SIGKILL)
    process.wait()
    errors = process.stderr.read().decode(errors="replace")[-2000:]
    assert exited is None, f"the sweep ended before it could be killed (exit {exited}): {errors}"
    partial = len(json.loads(manifest.read_text())["chunks"])
    assert 5 <= partial < 48, f"the run was not killed mid-way ({partial} of 48 chunks): {errors}"
    assert not [p for p in (out / "cases").iterdir() if p.name.startswith(".")], "a temporary part was left visible"

    assert main(args[3:] + ["--resume"]) == 0
    resumed = read_cases(out)
    reference = SweepConfig(axes={"a_over_s0": {"start": 0.3, "stop": 2.0, "num": 24},
                                  "wavelength_over_D": {"start": 2.0, "stop": 8.0, "num": 4, "spacing": "log"}},
                            replicates=2, chunk_cells=2, out=str(tmp_path / "whole"), threads=1, figures=False)
    whole = run_sweep(reference, progress=False, log=quiet)
    pd.testing.assert_frame_equal(resumed, read_cases(whole["out"]))
    pd.testing.assert_frame_equal(pd.read_parquet(out / "cells.parquet"), whole["cells"])


def test_an_interrupt_python_swallowed_still_stops_the_sweep_after_its_chunk(tmp_path):
    """A Ctrl-C that lands in a finalizer (a Warp array's __del__) is printed by Python as
    "Exception ignored" and the program goes on; floewarp.cli's SIGINT handler also sets an event,
    which run_sweep checks after each chunk it records. With the event set, the sweep stops after
    its first chunk as on Ctrl-C (SweepInterrupted, one chunk saved, no cell table), and --resume
    then finishes it with the tables of an uninterrupted run."""
    import threading

    from floewarp.sweep import SweepInterrupted

    interrupted = threading.Event()
    interrupted.set()
    config = small(tmp_path, "stopped")
    with pytest.raises(SweepInterrupted) as stopped:
        run_sweep(config, progress=False, log=quiet, interrupted=interrupted)
    assert (stopped.value.done, stopped.value.total) == (1, config.chunk_count) and config.chunk_count > 1
    assert not (tmp_path / "stopped" / "cells.parquet").exists()
    resumed = run_sweep(config, resume=True, progress=False, log=quiet)
    whole = run_sweep(small(tmp_path, "whole"), progress=False, log=quiet)
    pd.testing.assert_frame_equal(read_cases(resumed["out"]), read_cases(whole["out"]))


def test_changed_configuration_refuses_to_resume(tmp_path):
    """Resuming (or writing) into a folder made by another configuration is refused, naming what
    changed; the same configuration run again recomputes nothing."""
    run_sweep(small(tmp_path), progress=False, log=quiet)
    with pytest.raises(SweepError, match="different configuration.*seed"):
        run_sweep(small(tmp_path, seed=3), resume=True, progress=False, log=quiet)
    with pytest.raises(SweepError, match="cannot write.*replicates"):
        run_sweep(small(tmp_path, replicates=3), progress=False, log=quiet)
    for resume in (True, False):
        again = run_sweep(small(tmp_path), resume=resume, progress=False, log=quiet)
        assert again["chunks_run"] == 0


def test_unwritable_or_full_output_fails_at_once(tmp_path, monkeypatch):
    """An output folder that cannot be created, or a disk without room, fails before any case runs."""
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    with pytest.raises(SweepError, match="not writable"):
        run_sweep(small(tmp_path, out=str(blocker / "sweep")), progress=False, log=quiet)
    import shutil

    real = shutil.disk_usage
    monkeypatch.setattr(shutil, "disk_usage", lambda path: real(path)._replace(free=1000))
    with pytest.raises(SweepError, match="not enough free disk space"):
        run_sweep(small(tmp_path, "full"), progress=False, log=quiet)
    assert not list((tmp_path / "full" / "cases").iterdir())


def test_dask_local_cluster_gives_identical_tables(tmp_path):
    """Chunks run on a dask.distributed LocalCluster of 2 worker processes give the same tables
    as a local run."""
    pytest.importorskip("dask.distributed")
    local = run_sweep(small(tmp_path, "local"), progress=False, log=quiet)
    dask = run_sweep(small(tmp_path, "dask", workers=2), progress=False, log=quiet)
    pd.testing.assert_frame_equal(read_cases(local["out"]), read_cases(dask["out"]))
    pd.testing.assert_frame_equal(local["cells"], dask["cells"])


def test_missing_dask_says_how_to_install(tmp_path, monkeypatch):
    """Without Dask, --workers says how to install it."""
    monkeypatch.setitem(sys.modules, "dask.distributed", None)
    with pytest.raises(SweepError, match=r"pip install \"floewarp\[dist\]\""):
        run_sweep(small(tmp_path, workers=2), progress=False, log=quiet)


def test_toml_configuration_and_flags(tmp_path, capsys):
    """A TOML file sets the sweep; flags override it; --help lists the options with units."""
    path = tmp_path / "sweep.toml"
    path.write_text("""
[sweep]
replicates = 3
seed = 7
[axes]
a_over_s0 = {start = 0.5, stop = 1.5, num = 3}
frequency = {values = [0.8, 1.2]}
[fixed]
c_d = 0.02
[uncertain]
phase = {low = 0.0, high = 1.0}
""")
    with pytest.raises(SystemExit):
        main(["sweep", "--help"])
    text = capsys.readouterr().out
    for option in ("--axis", "--fixed", "--uncertain", "--replicates", "--resume", "--workers", "--scheduler", "--config"):
        assert option in text
    assert "N/m" in text and "rad" in text

    parser_args = argparse.Namespace(config=path, out=str(tmp_path / "t"), axis=None, fixed=["K=0.3"], uncertain=None,
                                     no_uncertain=False, replicates=None, seed=None, chunk_cells=None, device=None,
                                     threads=None, workers=None, scheduler=None, resume=False, rtol=None, quiet=True,
                                     no_figures=False, forcing=None)
    config = sweep_config(parser_args)
    assert config.replicates == 3 and config.seed == 7
    assert config.fixed == {"c_d": 0.02, "K": 0.3}
    assert config.cell_count == 6 and config.case_count == 18
    bad = tmp_path / "bad.toml"
    bad.write_text("[axes]\nspeed = {values = [1]}\n")
    with pytest.raises(SweepError, match="unknown axis column"):
        sweep_config(argparse.Namespace(**{**vars(parser_args), "config": bad, "fixed": None})).check()


def test_sharding_over_fake_devices_gives_the_same_tables(tmp_path):
    """Chunks sharded over several devices at once (here three CPU 'devices', one host thread
    each, as --device cuda:all does with GPUs) give the same tables as one device."""
    one = run_sweep(small(tmp_path, "one", chunk_cells=2), progress=False, log=quiet)
    many = run_sweep(small(tmp_path, "many", chunk_cells=2, device="cpu,cpu,cpu"), progress=False, log=quiet)
    pd.testing.assert_frame_equal(read_cases(one["out"]), read_cases(many["out"]))
    pd.testing.assert_frame_equal(one["cells"], many["cells"])
    with pytest.raises(ValueError, match="unknown device"):
        run_sweep(small(tmp_path, "bad", device="cpu,cuda:9"), progress=False, log=quiet)


def test_cells_carry_their_other_inputs(tmp_path):
    """A sweep over depth keeps each cell's depth in the cell table, and the ΔSurge predictor
    (Eq. 4 from the solitary-disk RAO) uses it: deeper water, same wavelength, less surge, as the
    linear slope-sliding limit a_surge = a / ((1 + c_m) tanh kh) says within 3 %."""
    config = SweepConfig(axes={"depth": {"values": [0.3, 3.0]}, "wavelength_over_D": {"values": [6.0]}},
                         fixed={"amplitude": 0.01}, replicates=1, uncertain={}, out=str(tmp_path / "depth"),
                         simulate={"max_step_periods": 0.125})
    cells = run_sweep(config, progress=False, log=quiet)["cells"]
    assert list(cells["depth"]) == [0.3, 3.0]
    # Linear slope sliding: a_surge = a / ((1 + c_m) tanh kh) depends on the cell's own depth.
    k = 2 * np.pi / cells["wavelength"]
    linear = 2 * 0.01 / (1.1 * np.tanh(k * cells["depth"])) * np.abs(np.sin(k * 0.42 / 2)) / 0.02
    np.testing.assert_allclose(cells["surge_predictor"], linear, rtol=0.03)
    assert linear.iloc[0] > 1.2 * linear.iloc[1]


def test_sweep_cells_report_rafting_and_overwash(tmp_path):
    """A sweep of disks without barriers (fixed edge_barrier = False) gives per cell p_rafted and
    p_overwash, the fractions of its replicates that rafted and were overwashed, and the
    quantiles of raft_time_fraction, from the per-case rows; with barriers nothing rafts."""
    config = small(tmp_path, fixed={"edge_barrier": False},
                   axes={"a_over_s0": {"start": 1.0, "stop": 2.0, "num": 2},
                         "wavelength_over_D": {"start": 1.7, "stop": 12.0, "num": 3, "spacing": "log"}})
    result = run_sweep(config, progress=False, log=quiet)
    cases = read_cases(config.out)
    cells = result["cells"]
    for cell, own in cases.groupby("cell"):
        assert cells.loc[cell, "p_rafted"] == np.mean(own["rafted"])
        assert cells.loc[cell, "p_overwash"] == np.mean(own["overwash"])
        assert cells.loc[cell, "raft_time_fraction_q50"] == pytest.approx(own["raft_time_fraction"].quantile(0.5), rel=1e-12)
    assert cells["p_rafted"].max() > 0 and cells["p_overwash"].max() > 0
    assert (cells.loc[cells["wavelength_over_D"] > 10, "p_rafted"] == 0).all()
    barrier = run_sweep(small(tmp_path, "barrier"), progress=False, log=quiet)["cells"]
    assert (barrier["p_rafted"] == 0).all()
