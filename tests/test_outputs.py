"""Outputs the field's tools read directly: units and descriptions in every Parquet table's
schema, the sweep's cell table as an xarray/NetCDF dataset with CF attributes, and sweep parts
that record every input of every case."""

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

import floewarp
from floewarp.cli import main
from floewarp.sweep import SweepConfig, read_cases, read_cells, run_sweep


def _assert_described(path):
    """Every column of the Parquet file at ``path`` carries a unit and a non-empty description."""
    schema = pq.read_schema(path)
    assert schema.metadata[b"floewarp_table"], path
    for field in schema:
        if field.name.startswith("__index_level"):
            continue
        metadata = field.metadata or {}
        assert b"unit" in metadata and metadata.get(b"description"), f"{path.name}: column {field.name!r} is not described"


@pytest.fixture(scope="module")
def small_sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "sweep"
    config = SweepConfig(axes={"a_over_s0": {"values": [0.6, 1.4, 2.0]}, "wavelength_over_D": {"values": [2.5, 5.0]}},
                         fixed={"c_d": 0.01}, replicates=3, chunk_cells=4, out=str(out), simulate={"max_step_periods": 0.125},
                         figures=False)
    run_sweep(config, progress=False, log=lambda *_: None)
    return config, out


def test_every_written_table_describes_its_columns(tmp_path, small_sweep, capsys):
    """The Parquet files of simulate, chain, sweep (parts and cells), validate and analyze all carry
    a unit and a description for every column, readable with pyarrow.parquet.read_schema, e.g. the
    summary's f_col is in Hz and the chains' dissipation_rate in W/m^2."""
    cases = tmp_path / "cases.csv"
    cases.write_text("label,frequency,amplitude,duration\na,1.0,0.02,20\nb,1.2,0.01,20\n")
    assert main(["simulate", str(cases), "--out", str(tmp_path / "simulate"), "--quiet"]) == 0
    assert main(["chain", "--out", str(tmp_path / "chain"), "--quiet"]) == 0
    sheet = floewarp.experiments.example_campaign(tmp_path / "campaign")
    assert main(["analyze", str(sheet), "--out", str(tmp_path / "analyze")]) == 0
    _, sweep_out = small_sweep
    files = (list((tmp_path / "simulate").glob("*.parquet")) + list((tmp_path / "chain").glob("*.parquet"))
             + list((tmp_path / "analyze").glob("*.parquet")) + list((sweep_out / "cases").glob("*.parquet"))
             + [sweep_out / "cells.parquet"])
    assert len(files) >= 8
    for path in files:
        _assert_described(path)
    summary = pq.read_schema(tmp_path / "simulate" / "summary.parquet")
    assert summary.field("f_col").metadata[b"unit"] == b"Hz"
    assert b"Eq. 13" in summary.field("v_col_mean").metadata[b"description"]
    chains = pq.read_schema(tmp_path / "chain" / "chains.parquet")
    assert chains.field("dissipation_rate").metadata[b"unit"] == b"W/m^2"
    cells = pq.read_schema(sweep_out / "cells.parquet")
    assert b"quantile" in cells.field("f_col_q95").metadata[b"description"]


def test_validation_tables_describe_their_columns(tmp_path, paper_result):
    """The validation tables (written by the same writer) describe every column, and the paper's
    nominal a/s0 (0.5, 1, 2) sits beside the measured a_m / s0 (0.43, 0.86, 1.72), each named."""
    from floewarp.schema import DERIVED_COLUMNS, SUMMARY_OUTPUT_COLUMNS, VALIDATION_COLUMNS
    from floewarp.tables import write_table
    from floewarp.validation import compare_with_paper

    table = compare_with_paper(paper_result.summary)
    assert sorted(set(table["paper_a_over_s0"])) == [0.5, 1.0, 2.0]
    np.testing.assert_allclose(sorted(set(np.round(table["a_over_s0"], 4))), [0.43, 0.86, 1.72])
    (path, _) = write_table(table, tmp_path, "validation_conditions", "validation_conditions",
                            (VALIDATION_COLUMNS, SUMMARY_OUTPUT_COLUMNS, DERIVED_COLUMNS, floewarp.INPUT_COLUMNS))
    _assert_described(path)


def test_sweep_cells_as_an_xarray_dataset_and_netcdf(small_sweep):
    """read_cells gives the cell table on the sweep's grid: dimensions a_over_s0 × wavelength_over_D
    with the axis values as coordinates, each variable equal to the Parquet cell table reshaped,
    and CF-style units and long_name on every variable and axis; cells.nc holds the same."""
    import xarray as xr

    config, out = small_sweep
    dataset = read_cells(out)
    assert isinstance(dataset, xr.Dataset)
    assert dict(dataset.sizes) == {"a_over_s0": 3, "wavelength_over_D": 2}
    np.testing.assert_allclose(dataset["a_over_s0"], [0.6, 1.4, 2.0])
    cells = pd.read_parquet(out / "cells.parquet")
    np.testing.assert_allclose(dataset["p_II"].values.ravel(), cells["p_II"].to_numpy())
    np.testing.assert_allclose(dataset["f_col_mean"].values.ravel(), cells["f_col_mean"].to_numpy(), equal_nan=True)
    for name, variable in {**dataset.data_vars, **dataset.coords}.items():
        assert "units" in variable.attrs and variable.attrs.get("long_name"), name
    assert dataset["f_col_mean"].attrs["units"] == "Hz" and dataset["p_I"].attrs["units"] == "1"
    assert dataset.attrs["Conventions"].startswith("CF") and dataset.attrs["sweep_digest"] == config.digest()
    with xr.open_dataset(out / "cells.nc", engine="h5netcdf") as stored:
        np.testing.assert_allclose(stored["p_III"], dataset["p_III"])


def test_sweep_parts_record_every_input(small_sweep):
    """Each case in the parts carries every input column, those the sweep varied, held fixed or
    drew, and the defaults it ran with, so a case can be rerun from its row alone: rerunning three
    of them from their rows gives the same collision counts."""
    _, out = small_sweep
    cases = read_cases(out)
    inputs = [c for c in floewarp.INPUT_COLUMNS if c != "wavelength"]
    assert set(inputs) <= set(cases.columns)
    assert (cases["c_d"] == 0.01).all() and (cases["depth"] == 0.83).all()
    assert cases["K"].nunique() == len(cases)  # drawn per replicate
    chosen = cases.iloc[[0, 7, 15]]
    again = floewarp.simulate(chosen[inputs], max_step_periods=0.125).summary
    np.testing.assert_array_equal(again["n_collisions"], chosen["n_collisions"])
