"""Bad input is refused before any launch, with the column, the rows and the allowed range;
failed cases are flagged, never returned as numbers; event overflow is reported."""

import dataclasses

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.sweep.config import SWEEP_OPTIONS


def _cases(**columns):
    base = {"frequency": [1.0, 1.2, 0.8], "amplitude": [0.02, 0.02, 0.02]}
    base.update(columns)
    return pd.DataFrame(base, index=["a", "b", "c"])


@pytest.mark.parametrize("column, values, bad_rows, allowed", [
    ("diameter", [0.4, 0.0, 0.4], ["b"], "(0, inf)"),
    ("mass", [1.2, 1.2, -1.0], ["c"], "(0, inf)"),
    ("depth", [0.0, 0.83, 0.83], ["a"], "(0, inf)"),
    ("frequency", [1.0, -1.0, 0.0], ["b", "c"], "(0, inf)"),
    ("duration", [60.0, 0.0, 60.0], ["b"], "(0, inf)"),
    ("amplitude", [0.02, -0.01, 0.02], ["b"], "[0, inf)"),
    ("c_d", [-0.1, 0.0, 0.0], ["a"], "[0, inf)"),
    ("K", [0.3, 0.3, -0.3], ["c"], "[0, inf)"),
    ("C", [-0.5, 0.5, 0.5], ["a"], "[0, inf)"),
    ("restitution", [1.0, 1.2, -0.1], ["b", "c"], "[0, 1]"),
    ("s0", [0.02, 0.0, -0.01], ["b", "c"], "(0, inf)"),
])
def test_out_of_range_values_name_column_rows_and_range(column, values, bad_rows, allowed):
    """Out-of-range values raise ValueError naming the column, every offending row label and the
    allowed range; s0 <= 0 is an initial overlap of the disks."""
    with pytest.raises(ValueError) as error:
        floewarp.simulate(_cases(**{column: values}))
    message = str(error.value)
    assert f"'{column}'" in message and allowed in message
    for label in "abc":
        assert (repr(label) in message) == (label in bad_rows), message


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
def test_nan_and_inf_are_refused(value):
    """NaN or inf in any input column is refused with its column and rows."""
    with pytest.raises(ValueError, match=r"'c_d' has NaN or inf in row\(s\) 'b'"):
        floewarp.simulate(_cases(c_d=[0.0, value, 0.0]))


def test_unknown_column_is_refused_but_paper_columns_pass():
    """An unknown column is an error; paper_... columns are carried through to the summary."""
    with pytest.raises(ValueError, match="unknown column.*'frequncy'"):
        floewarp.simulate(pd.DataFrame({"frequncy": [1.0]}))
    summary = floewarp.simulate(_cases(paper_note=["x", "y", "z"]), max_step_periods=0.25).summary
    assert list(summary["paper_note"]) == ["x", "y", "z"]


def test_frequency_and_wavelength_together_are_refused():
    """The wave is given by frequency or wavelength, not both (a column is then missing its pair)."""
    with pytest.raises(ValueError, match="'frequency' and 'wavelength'"):
        floewarp.simulate(_cases(wavelength=[1.5, 1.5, 1.5]))


def test_empty_and_non_numeric_tables_are_refused():
    """An empty table and a non-numeric column are refused; a word names its rows and what the
    column takes: a number, or for M_d a number or the word 'auto'."""
    with pytest.raises(ValueError, match="empty"):
        floewarp.simulate(pd.DataFrame({"frequency": []}))
    with pytest.raises(ValueError, match=r"column 'amplitude' has 'big' in row\(s\) 'a', 'b', 'c'; allowed: a number \[m\]"):
        floewarp.simulate(_cases(amplitude=["big", "small", "tiny"]))
    with pytest.raises(ValueError, match=r"column 'M_d' has 'autp' in row\(s\) 'b'; allowed: a number \[N\] or the word 'auto'"):
        floewarp.simulate(_cases(M_d=[0.01, "autp", "auto"]))


@pytest.mark.parametrize("options, fragment", [
    (dict(rtol=0.0), "'rtol'"),
    (dict(rtol=0.5), "'rtol'"),
    (dict(atol=-1.0), "'atol'"),
    (dict(method="rk4", dt=0.0), "'dt'"),
    (dict(method="rk4", dt=0.5), "'dt'"),
    (dict(method="euler"), "'method'"),
    (dict(max_step_periods=1.0), "'max_step_periods'"),
    (dict(max_steps=0), "'max_steps'"),
    (dict(event_capacity=-1), "'event_capacity'"),
    (dict(trajectories=["nope"]), "'trajectories'"),
])
def test_bad_options_are_refused(options, fragment):
    """Steps, tolerances and other options outside their range raise ValueError naming the option."""
    with pytest.raises(ValueError, match=fragment):
        floewarp.simulate(_cases(), **options)


def test_unknown_device_is_refused():
    """An unknown device is refused with the list of devices there are."""
    with pytest.raises(ValueError, match="available devices"):
        floewarp.simulate(_cases(), device="cuda:7")
    with pytest.raises(ValueError, match="unknown device"):
        floewarp.simulate(_cases(), device="tpu")


def test_nonfinite_case_is_flagged_not_returned():
    """A case whose state turns non-finite (a 1e-300 kg disk under RK4) is flagged in status and its
    numbers are NaN; its neighbour in the batch is unaffected."""
    cases = pd.DataFrame({"mass": [1e-300, 1.2], "amplitude": [0.02, 0.02]}, index=["bad", "good"])
    summary = floewarp.simulate(cases, method="rk4", dt=1e-3).summary
    assert "nonfinite" in summary.loc["bad", "status"]
    for column in ("n_collisions", "f_col", "separation_mean", "surge_amplitude_1", "min_gap"):
        assert np.isnan(summary.loc["bad", column])
    assert summary.loc["good", "status"] == "ok" and summary.loc["good", "n_collisions"] > 0


def test_step_budget_exhaustion_is_flagged():
    """A case that runs out of steps (here: a tolerance of 1e-13 needs far more steps than the cap
    alone, whose 960–1152 steps fit in the budget of 1200) is flagged 'max_steps' with NaN
    statistics."""
    summary = floewarp.simulate(_cases(), max_steps=1200, rtol=1e-13, atol=1e-15).summary
    assert (summary["status"] == "max_steps").all()
    assert summary["f_col"].isna().all()


def test_records_too_long_for_the_step_budget_are_refused_before_running():
    """duration = 1e9 s needs at least duration / (T/16) = 1.6e10 steps, past max_steps: refused at
    once (naming the case, the step count and what to change) instead of running into max_steps;
    with RK4, duration / dt counts the same way."""
    cases = _cases(duration=[60.0, 1e9, 60.0])
    with pytest.raises(ValueError, match=r"case\(s\) 'b' need at least 1.92e\+10 steps .* max_steps = 5000000: shorten 'duration'"):
        floewarp.simulate(cases)
    with pytest.raises(ValueError, match=r"'b' need at least 1e\+12 steps \(duration / dt\)"):
        floewarp.simulate(cases, method="rk4", dt=1e-3)


def test_a_long_run_warns_with_its_estimate(monkeypatch):
    """A run whose estimated kernel time passes the stated limit warns with the estimate before it
    starts (here the limit is lowered to 0.1 ms so that a short run shows it)."""
    import floewarp.engine as engine

    monkeypatch.setattr(engine, "LONG_RUN_SECONDS", 1e-4)
    with pytest.warns(engine.LongRunWarning, match="needs at least .* integrator steps: about"):
        floewarp.simulate(_cases(duration=[600.0, 600.0, 600.0]), max_step_periods=0.25)


def test_event_overflow_is_counted_and_reported():
    """With a small event capacity the extra collisions are counted, reported in status and
    events_dropped, and the summary statistics are those of the full run."""
    cases = _cases()
    full = floewarp.simulate(cases)
    small = floewarp.simulate(cases, event_capacity=2)
    counts = full.summary["n_collisions"]
    assert (counts > 2).all()
    assert (small.summary["events_dropped"] == counts - 2).all()
    assert small.summary["status"].str.contains("event_overflow").all()
    assert (small.events.groupby("case").size() == 2).all()
    for column in ("n_collisions", "f_col", "v_col_mean", "v_col_max"):
        np.testing.assert_array_equal(small.summary[column], full.summary[column])


def test_simulate_options_are_one_checked_frozen_record():
    """The options of simulate are one frozen SimulateOptions: its docstring states every field;
    simulate's keywords change the same record (same bits as passing the record); a bad value is
    refused when the record is made, naming it; a sweep's [simulate] table changes the sweep's own
    defaults (no event table) and nothing else, and an unknown key is named."""
    options = floewarp.SimulateOptions()
    for name in options.names():
        assert f"{name} [" in options.__doc__ or f"{name}:" in options.__doc__, name
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.rtol = 1e-3
    cases = _cases()
    by_keyword = floewarp.simulate(cases, rtol=1e-9, max_step_periods=0.125).summary
    by_record = floewarp.simulate(cases, options=options.replace(rtol=1e-9, max_step_periods=0.125)).summary
    pd.testing.assert_frame_equal(by_keyword, by_record)
    with pytest.raises(ValueError, match="option 'max_step_periods' = 0.5 out of range"):
        floewarp.SimulateOptions(max_step_periods=0.5)
    with pytest.raises(ValueError, match=r"unknown option\(s\) \['rtoll'\]"):
        options.replace(rtoll=1e-9)
    config = floewarp.SweepConfig(simulate={"rtol": 1e-9})
    assert config.simulate_options() == SWEEP_OPTIONS.replace(rtol=1e-9) and SWEEP_OPTIONS.event_capacity == 0
    with pytest.raises(floewarp.SweepError, match="rtoll"):
        floewarp.SweepConfig(simulate={"rtoll": 1e-9}).check()
