"""The public contract: grid(), tables, trajectories, files and the command line."""

import importlib
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import warp as wp

import floewarp
from floewarp.cli import main


def test_public_names_are_exported_once():
    """The public API lives at the package top level."""
    for name in ("simulate", "grid", "paper_cases", "extended_cases", "run_validation", "INPUT_COLUMNS"):
        assert name in floewarp.__all__ and hasattr(floewarp, name)
    assert len(floewarp.paper_cases()) == 22


def test_import_loads_only_what_is_used(tmp_path):
    """`import floewarp` loads a module when one of its names is first used: every public name and
    submodule resolves, and a process that only simulates never loads matplotlib or scipy."""
    for name in floewarp.__all__:
        assert getattr(floewarp, name) is not None, name
    assert floewarp.sweep.run_sweep is floewarp.run_sweep and floewarp.calibration.calibrate is floewarp.calibrate
    script = ("import sys, floewarp; floewarp.simulate(floewarp.paper_cases().iloc[:1]); "
              "print(sorted(m for m in ('matplotlib', 'scipy', 'xarray') if m in sys.modules))")
    # From another folder, so that the installed package (not the source tree) is imported.
    completed = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip() == "[]", completed.stdout


def test_the_guide_documents_every_column():
    """Every input and output column appears in the tables of the user's guide (docs/python.md,
    the page the README's table of inputs moved to)."""
    guide = (Path(__file__).resolve().parents[1] / "docs" / "python.md").read_text()
    for name in list(floewarp.INPUT_COLUMNS) + list(floewarp.SUMMARY_OUTPUT_COLUMNS) + list(floewarp.EVENT_COLUMNS):
        assert f"`{name}`" in guide, name


def test_grid_is_the_cartesian_product_in_dimensionless_axes():
    """grid(a_over_s0, wavelength_over_D, fixed...) spans every combination, last axis fastest."""
    cases = floewarp.grid(a_over_s0=[0.5, 1, 2], wavelength_over_D=[2.0, 4.0], c_d=0.01)
    assert len(cases) == 6
    np.testing.assert_allclose(cases["amplitude"], np.repeat([0.01, 0.02, 0.04], 2))
    np.testing.assert_allclose(cases["wavelength"], np.tile([0.8, 1.6], 3))
    summary = floewarp.simulate(cases, max_step_periods=0.25).summary
    np.testing.assert_allclose(summary["wavelength_over_D"], np.tile([2.0, 4.0], 3))
    np.testing.assert_allclose(summary["a_over_s0"], np.repeat([0.5, 1, 2], 2))
    with pytest.raises(ValueError, match="unknown column 'speed'"):
        floewarp.grid(speed=[1, 2])


def test_summary_and_event_columns():
    """Every documented output column is present; events carry the case label and V_col = ½|v1 − v2|."""
    result = floewarp.simulate(pd.DataFrame({"amplitude": [0.02]}, index=["fig10"]))
    for column in floewarp.SUMMARY_OUTPUT_COLUMNS:
        assert column in result.summary.columns
    for column in floewarp.INPUT_COLUMNS:
        if column != "wavelength":
            assert column in result.summary.columns
    assert list(result.events.columns) == list(floewarp.EVENT_COLUMNS)
    assert (result.events["case"] == "fig10").all()
    assert list(result.events["k"]) == list(range(len(result.events)))


def test_event_velocities_are_the_disks_velocities_going_into_contact():
    """Each event's v1, v2 are the disks' velocities just before the contact: the 2 kHz sampled
    trajectory 0.5 ms before the event time agrees within what the forcing changes in 0.5 ms
    (|Ẍ| < 1 m/s², so 0.5 mm/s), and V_col (Eq. 13) is half their difference; the disks then
    separate (the trajectory just after has V1 < V2)."""
    result = floewarp.simulate(pd.DataFrame({"amplitude": [0.02]}, index=["fig10"]), trajectories=True,
                               sample_rate=2000.0)
    trajectory = result.trajectories.set_index("t")
    times = trajectory.index.to_numpy()
    assert len(result.events) >= 4
    for _, event in result.events.iterrows():
        before = times[np.searchsorted(times, event["t"]) - 1]
        after = times[np.searchsorted(times, event["t"]) + 1]
        assert event["t"] - before <= 5e-4 + 1e-12
        np.testing.assert_allclose(event["v1"], trajectory.loc[before, "V1"], atol=5e-4)
        np.testing.assert_allclose(event["v2"], trajectory.loc[before, "V2"], atol=5e-4)
        sampled = 0.5 * abs(trajectory.loc[before, "V1"] - trajectory.loc[before, "V2"])
        np.testing.assert_allclose(event["v_col"], sampled, atol=5e-4)
        assert trajectory.loc[after, "V1"] < trajectory.loc[after, "V2"]


def test_regimes_follow_the_papers_definition():
    """Sec. II D: regime I is no collision, III is one to three collisions, II is more than three,
    from literal counts; and an engine run whose record holds exactly three collisions (the
    Fig. 10 condition cut at 26 s: collisions near 8.8, 15.8 and 22.8 s, the next near 29.8 s)
    is regime III."""
    np.testing.assert_array_equal(floewarp.regime_of([0, 1, 2, 3, 4, 5, 40]), ["I", "III", "III", "III", "II", "II", "II"])
    cases = floewarp.paper_cases().loc[["a20_f1"]].assign(duration=26.0)
    row = floewarp.simulate(cases).summary.iloc[0]
    assert row["n_collisions"] == 3
    assert row["regime"] == "III"


def test_trajectories_sampled_at_the_tracking_rate():
    """Selected cases get X1, X2, V1, V2 sampled at 200 Hz from t = 0 to the end of the record."""
    cases = pd.DataFrame({"amplitude": [0.02, 0.01], "duration": [10.0, 10.0]}, index=["x", "y"])
    result = floewarp.simulate(cases, trajectories=["y"], sample_rate=200.0)
    trajectory = result.trajectories
    assert set(trajectory["case"]) == {"y"}
    assert len(trajectory) == 2001
    np.testing.assert_allclose(np.diff(trajectory["t"]), 0.005)
    np.testing.assert_allclose(trajectory.iloc[0][["X1", "X2", "V1", "V2"]].to_numpy(dtype=float), [0, 0.42, 0, 0])


def test_results_write_parquet_and_csv(tmp_path):
    """to_files writes summary and events as Parquet and CSV that read back equal."""
    result = floewarp.simulate(pd.DataFrame({"amplitude": [0.02]}))
    paths = result.to_files(tmp_path)
    assert {p.name for p in paths} == {"summary.parquet", "summary.csv", "events.parquet", "events.csv"}
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "events.parquet"), result.events)


def test_cli_simulate_and_bad_input(tmp_path, capsys):
    """`floewarp simulate CASES.csv` writes the tables; bad input exits 2 with the message."""
    path = tmp_path / "cases.csv"
    pd.DataFrame({"frequency": [1.0, 1.2], "amplitude": [0.02, 0.01]}, index=["p", "q"]).to_csv(path)
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 0
    assert (tmp_path / "out" / "summary.parquet").exists()
    pd.DataFrame({"frequency": [1.0], "K": [-1.0]}).to_csv(path)
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    assert "'K' out of range" in capsys.readouterr().err


def test_cli_validate_quick(tmp_path):
    """`floewarp validate --quick` writes the comparison tables and the five figures."""
    assert main(["validate", "--quick", "--out", str(tmp_path)]) == 0
    table = pd.read_parquet(tmp_path / "validation_conditions.parquet")
    assert len(table) == 22 and table["regime_ok"].all()
    for name in ("fig12_agreement", "fig10_displacements", "fig11_fcol_vcol", "fig13_extended", "sensitivity_envelope"):
        assert (tmp_path / f"{name}.png").stat().st_size > 10_000


# Each module in the mode NVRTC builds it fastest on 2 cores: the two-disk module's one large
# kernel body takes the optimiser 110 s (15 s in debug mode); the chain's many small kernels take
# 16 s in release mode, 40 s in debug mode (bounds checks on every array access).
@pytest.mark.parametrize("module_name, mode", [("floewarp.kernels.two_disk", "debug"), ("floewarp.kernels.chain", "release")])
def test_kernel_modules_compile_for_a_gpu_without_one(module_name, mode):
    """CI has no GPU, yet the GPU runs the same kernels: each kernel module is compiled here for an
    H100 (sm_90, PTX through Warp's bundled NVRTC), so a construct that only the CUDA code path
    rejects fails in CI instead of on the lent machine.

    A debug build puts the same source through the same NVRTC front end, which is where such a
    construct is refused, without the optimiser. The module's own mode is restored afterwards, so
    the rest of the session runs its release build."""
    module = importlib.import_module(module_name)
    own_mode = wp.get_module(module.__name__).options.get("mode")
    wp.set_module_options({"mode": mode}, module=module)
    try:
        paths = wp.compile_aot_module(module, arch=90, use_ptx=True)
    except RuntimeError as error:  # a Warp build without NVRTC; a compile error raises Exception
        if "nvrtc" in str(error).lower():
            pytest.skip(f"no CUDA compiler in this Warp build: {error}")
        raise
    finally:
        wp.set_module_options({"mode": own_mode}, module=module)
    ptx = paths[0].read_text()
    kernels = [name for name, value in vars(module).items() if isinstance(value, wp.Kernel)]
    assert kernels
    for name in kernels:
        assert f"{getattr(module, name).key}" in ptx
