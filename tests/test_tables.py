"""Every table a user reads, recomputed from the rows it summarises with plain numpy: the
two-disk summary from its own events and 200 Hz tracks, the sweep's cell table from its cases,
the chain summary from its floes and events, the validation table from the summary, and the
measurement toolkit's collision summary from hand-written events."""

import math

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.chains import simulate_chains
from floewarp.experiments import collision_summary
from floewarp.sweep import SweepConfig, read_cases, run_sweep
from floewarp.validation import compare_with_paper

SAMPLE_RATE = 200.0


def _expected_regime(count):
    """Sec. II D, written out: I without collisions, III for one to three, II for more."""
    return "I" if count == 0 else ("III" if count <= 3 else "II")


@pytest.fixture(scope="module")
def tracked(random_cases):
    return floewarp.simulate(random_cases, trajectories=True, sample_rate=SAMPLE_RATE, event_capacity=1000)


def test_summary_collision_columns_from_the_event_table(tracked):
    """Per case: n_collisions is the number of its events, t_first the first event time, f_col
    = (n − 1) / (t_last − t_first) (0 below two collisions), v_col_mean / v_col_max the mean and
    largest event V_col (NaN without collisions), regime by Sec. II D, events_logged the rows."""
    summary, events = tracked.summary, tracked.events
    assert (summary["n_collisions"] > 3).sum() >= 5
    for label, row in summary.iterrows():
        own = events[events["case"] == label]
        n = len(own)
        assert row["n_collisions"] == n and row["events_logged"] == n, label
        assert row["regime"] == _expected_regime(n), label
        if n == 0:
            assert row["f_col"] == 0 and np.isnan(row["v_col_mean"]) and np.isnan(row["t_first"])
            continue
        times = own["t"].to_numpy()
        assert row["t_first"] == times.min()
        expected_f_col = (n - 1) / (times.max() - times.min()) if n >= 2 else 0.0
        np.testing.assert_allclose(row["f_col"], expected_f_col, rtol=1e-12, err_msg=label)
        np.testing.assert_allclose(row["v_col_mean"], own["v_col"].mean(), rtol=1e-12, err_msg=label)
        assert row["v_col_max"] == own["v_col"].max()


def test_summary_steady_window_columns_from_the_tracks(tracked):
    """Per case, over the steady window [steady_start, duration] of the 200 Hz tracks: the mean gap
    X2 − X1 − D, the midpoint displacement, and each disk's surge from a least-squares fit
    d_j ≈ c0 + c1 t + A cos ωt + B sin ωt (amplitude hypot(A, B), phase atan2(B, A)) agree with the
    summary, which integrates the dense output instead (Simpson); ΔSurge = ā |e^{iφ1} − e^{iφ2}|
    (Eq. 4) and the RAO a_surge tanh(kh) / a_m (Eq. 1) follow; the smallest pitched gap of the
    tracks (Eqs. 9–10) is within 2 mm above min_gap and never more than 0.02 mm below it."""
    summary, tracks = tracked.summary, tracked.trajectories
    for label, row in summary.iterrows():
        own = tracks[tracks["case"] == label]
        t = own["t"].to_numpy()
        window = t >= row["steady_start"] - 1e-9
        x1, x2 = own["X1"].to_numpy(), own["X2"].to_numpy()
        d1, d2 = x1 - 0.0, x2 - (row["diameter"] + row["s0"])
        start = row["steady_start"]

        def mean(values):
            """Time average over [steady_start, duration] by the trapezoid rule on the samples,
            with the value at steady_start (between two samples) interpolated."""
            times = np.concatenate([[start], t[window]])
            samples = np.concatenate([[np.interp(start, t, values)], values[window]])
            return np.trapezoid(samples, times) / (times[-1] - times[0])

        np.testing.assert_allclose(row["separation_mean"], mean(x2 - x1 - row["diameter"]), rtol=0, atol=2e-5, err_msg=label)
        np.testing.assert_allclose(row["midpoint_drift"], mean(0.5 * (d1 + d2)), rtol=0, atol=2e-5, err_msg=label)
        omega = 2 * math.pi * row["frequency"]
        tw = t[window]
        basis = np.stack([np.ones_like(tw), tw - tw.mean(), np.cos(omega * tw), np.sin(omega * tw)], axis=1)
        surges = []
        for j, d in ((1, d1), (2, d2)):
            (_, _, a, b), *_ = np.linalg.lstsq(basis, d[window], rcond=None)
            amplitude, phase = math.hypot(a, b), math.atan2(b, a) % (2 * math.pi)
            surges.append((amplitude, phase))
            np.testing.assert_allclose(row[f"surge_amplitude_{j}"], amplitude, rtol=2e-3, atol=2e-5, err_msg=label)
            assert abs(math.remainder(row[f"surge_phase_{j}"] - phase, 2 * math.pi)) < 2e-3 + 2e-5 / max(amplitude, 1e-9)
            np.testing.assert_allclose(row[f"surge_rao_{j}"],
                                       row[f"surge_amplitude_{j}"] * math.tanh(row["wavenumber"] * row["depth"]) / row["amplitude"],
                                       rtol=1e-12)
        (a1, p1), (a2, p2) = surges
        np.testing.assert_allclose(row["relative_surge"], 0.5 * (a1 + a2) * abs(np.exp(1j * p1) - np.exp(1j * p2)),
                                   rtol=5e-3, atol=5e-5, err_msg=label)
        envelope = row["amplitude"] * np.where(t < row["t_s"], (t / row["t_s"]) ** row["beta"], 1.0)
        k = row["wavenumber"]
        slope = lambda x: envelope * k * np.cos(k * x - omega * t + row["phase"])  # noqa: E731
        half = lambda x: row["diameter"] / (2 * np.sqrt(1 + slope(x) ** 2))  # noqa: E731
        pitched_gap = (x2 - half(x2)) - (x1 + half(x1))
        # min_gap is the smallest of the gaps at the kernel's contact-search points (4 per step of at
        # most T/16), so between two of them the gap can dip by up to ½ |s''| (T/128)² < 2e-5 m more.
        assert row["min_gap"] <= pitched_gap.min() + 2e-5, label
        assert pitched_gap.min() - row["min_gap"] < 2e-3, label


def test_sweep_cell_table_from_its_cases(tmp_path):
    """Per cell of a sweep, from its replicate rows: mean collision count, mean, standard deviation
    (ddof 1) and quantiles (linear interpolation) of f_col over the replicates, the same of V_col
    over the replicates that collided, the mean ΔSurge, the replicate count and the cell's inputs."""
    config = SweepConfig(axes={"a_over_s0": {"values": [0.6, 1.4]}, "wavelength_over_D": {"values": [2.5, 4.0, 7.0]}},
                         replicates=6, chunk_cells=4, out=str(tmp_path / "sweep"), simulate={"max_step_periods": 0.125},
                         figures=False)
    cells = run_sweep(config, progress=False, log=lambda *_: None)["cells"]
    cases = read_cases(config.out)
    assert (cells["n_collisions_mean"] > 0).sum() >= 2
    for cell, own in cases.groupby("cell"):
        row = cells.loc[cell]
        assert row["replicates"] == len(own) == 6
        np.testing.assert_allclose(row["a_over_s0"], own["a_over_s0"].iloc[0])
        np.testing.assert_allclose(row["n_collisions_mean"], own["n_collisions"].to_numpy().mean(), rtol=1e-12)
        np.testing.assert_allclose(row["relative_surge_mean"], own["relative_surge"].to_numpy().mean(), rtol=1e-12)
        f_col = own["f_col"].to_numpy()
        np.testing.assert_allclose(row["f_col_mean"], f_col.mean(), rtol=1e-12)
        np.testing.assert_allclose(row["f_col_std"], f_col.std(ddof=1), rtol=1e-12, atol=1e-15)
        for q in (0.05, 0.25, 0.5, 0.75, 0.95):
            np.testing.assert_allclose(row[f"f_col_q{round(q * 100):02d}"], np.quantile(f_col, q), rtol=1e-12, atol=1e-15)
        v_col = own["v_col_mean"].to_numpy()
        v_col = v_col[np.isfinite(v_col)]
        if len(v_col):
            np.testing.assert_allclose(row["v_col_mean_mean"], v_col.mean(), rtol=1e-12)
            np.testing.assert_allclose(row["v_col_mean_q50"], np.median(v_col), rtol=1e-12)
        else:
            assert np.isnan(row["v_col_mean_mean"])


def test_sweep_cells_leave_failed_cases_out_of_the_statistics(tmp_path):
    """With a step budget too small for the shorter waves (more steps per record), their cases are
    flagged max_steps: p_failed is the fraction of such cases, and the regime probabilities and
    f_col statistics come from the cases that ran, as the replicate rows say."""
    config = SweepConfig(axes={"a_over_s0": {"values": [1.0]}, "wavelength_over_D": {"values": [2.5, 4.0, 7.0]}},
                         replicates=4, chunk_cells=3, out=str(tmp_path / "budget"),
                         simulate={"max_step_periods": 0.125, "max_steps": 2400}, figures=False)
    cells = run_sweep(config, progress=False, log=lambda *_: None)["cells"]
    cases = read_cases(config.out)
    failed = cases["status"].str.contains("max_steps")
    assert 0 < failed.sum() < len(cases)
    for cell, own in cases.groupby("cell"):
        bad = own["status"].str.contains("max_steps").to_numpy()
        ran = own[~bad]
        assert cells.loc[cell, "p_failed"] == bad.mean()
        for regime, selected in (("I", ran["n_collisions"] == 0), ("II", ran["n_collisions"] > 3),
                                 ("III", (ran["n_collisions"] >= 1) & (ran["n_collisions"] <= 3))):
            assert cells.loc[cell, f"p_{regime}"] == selected.sum() / len(own), (cell, regime)
        if len(ran):
            np.testing.assert_allclose(cells.loc[cell, "f_col_mean"], ran["f_col"].mean(), rtol=1e-12)
        else:
            assert np.isnan(cells.loc[cell, "f_col_mean"])


def test_chain_summary_from_its_floes_and_events():
    """An unforced open chain of 30 floes with random velocities and ε = 0.7 (a granular gas): its
    collision count is the number of events and the sum of the floes' counts; the rate per floe is
    count / (floes × duration); V_col mean is the events' mean and each V_col quantile is within the
    histogram's ±12 % of the events' quantile (the smallest V_col with at least that fraction at or
    below it); the dissipated energy is the kinetic energy lost (inertia m (1 + c_m)), almost all of
    it Σ ½ μ (1 − ε²) Δv² of the logged collisions; the span, the contact fraction (gaps ≤ 1 nm) and
    gap_cv (std / mean of the gaps) follow from the final positions."""
    rng = np.random.default_rng(11)
    n = 30
    diameter = rng.uniform(0.3, 0.5, n)
    mass = 636.0 * np.pi * diameter**2 / 4 * 0.015
    gaps = rng.uniform(0.0, 0.05, n - 1)
    position = np.concatenate([[0.0], np.cumsum(diameter[:-1] / 2 + diameter[1:] / 2 + gaps)])
    velocity = rng.uniform(-0.2, 0.2, n)
    floes = pd.DataFrame({"chain": "gas", "position": position, "diameter": diameter, "mass": mass, "velocity": velocity})
    chains = pd.DataFrame({"floe_count": [n], "boundary": "open", "amplitude": 0.0, "c_d": 0.0, "t_s": 0.0,
                           "restitution": 0.7, "duration": 5.0}, index=["gas"])
    result = simulate_chains(chains, floes=floes, event_capacity=10000, keep_floes=True, dt=1e-3)
    row, events, final = result.summary.loc["gas"], result.events, result.floes
    assert row["status"] == "ok" and row["collisions"] > 50
    assert row["collisions"] == len(events) == final["collisions"].sum()
    np.testing.assert_allclose(row["collision_rate_per_floe"], len(events) / (n * 5.0), rtol=1e-12)
    np.testing.assert_allclose(row["v_col_mean"], events["v_col"].mean(), rtol=1e-12)
    for q in (0.05, 0.25, 0.5, 0.75, 0.95):
        np.testing.assert_allclose(row[f"v_col_q{round(q * 100):02d}"], np.quantile(events["v_col"], q, method="inverted_cdf"), rtol=0.12)
    back, front = mass[events["pair"]], mass[events["pair"] + 1]
    # Energies of the floes' inertia m (1 + c_m), c_m = 0.1 (Eq. 5). The event log holds the collisions;
    # contacts slower than the resting speed are plastic and not logged, but dissipate too.
    lost = np.sum(0.5 * 1.1 * back * front / (back + front) * (1 - 0.7**2) * (events["v_back"] - events["v_front"]) ** 2)
    assert lost <= row["dissipated_energy"] * (1 + 1e-12) and lost > 0.95 * row["dissipated_energy"]
    kinetic = 0.5 * 1.1 * (np.sum(mass * velocity**2) - np.sum(final["mass"] * final["velocity"] ** 2))
    np.testing.assert_allclose(row["dissipated_energy"], kinetic, rtol=1e-9)
    x, d = final["position"].to_numpy(), final["diameter"].to_numpy()
    np.testing.assert_allclose(row["length"], (x[-1] - x[0]) + 0.5 * (d[0] + d[-1]), rtol=1e-12)
    final_gaps = (x[1:] - d[1:] / 2) - (x[:-1] + d[:-1] / 2)
    np.testing.assert_allclose(row["contact_fraction"], np.mean(final_gaps <= 1e-9))
    np.testing.assert_allclose(row["gap_cv"], final_gaps.std() / final_gaps.mean(), rtol=1e-9)


def test_validation_table_from_the_summary(paper_result):
    """The validation table's checks, recomputed: regime_ok is the model regime against the paper's
    basic model; f_col_ok and v_col_ok (regime II tests only) are the stated ranges widened by 10 %
    and 25 %; agreement compares the model with the observed regime (Fig. 12)."""
    summary = paper_result.summary
    table = compare_with_paper(summary)
    for label, row in summary.iterrows():
        checks = table.loc[label]
        assert checks["regime_ok"] == (row["regime"] == row["paper_model_regime"])
        assert checks["agreement"] == ("regime agrees" if row["regime"] == row["paper_regime"] else "regime differs")
        if row["paper_regime"] != "II":
            assert np.isnan(checks["f_col_ok"]) and np.isnan(checks["v_col_ok"])
            continue
        f_ok = row["paper_f_col_min"] * 0.9 <= row["f_col"] <= row["paper_f_col_max"] * 1.1
        v_ok = row["paper_v_col_min"] * 0.75 <= row["v_col_mean"] <= row["paper_v_col_max"] * 1.25
        assert bool(checks["f_col_ok"]) == f_ok and bool(checks["v_col_ok"]) == v_ok, label


def test_measured_collision_summary_from_hand_written_events():
    """The toolkit's per-run summary of literal events: 4 collisions at 1, 3, 6 and 10 s give
    f_col = 3 / 9 s, the V_col mean and max, t_first = 1 s and regime II; one event gives f_col = 0
    and regime III; none gives regime I with NaN velocities."""
    events = pd.DataFrame({"t": [1.0, 3.0, 6.0, 10.0], "v_col": [0.01, 0.03, 0.02, 0.06]})
    summary = collision_summary(events)
    assert summary["n_collisions"] == 4 and summary["regime"] == "II" and summary["t_first"] == 1.0
    assert summary["f_col"] == pytest.approx(1 / 3)
    assert summary["v_col_mean"] == pytest.approx(0.03) and summary["v_col_max"] == 0.06
    one = collision_summary(events.iloc[:1])
    assert one["f_col"] == 0 and one["regime"] == "III"
    none = collision_summary(events.iloc[:0])
    assert none["regime"] == "I" and np.isnan(none["v_col_mean"])
