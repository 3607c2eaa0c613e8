"""The calibration of the unmeasured inputs: the tracked V_col against the experiments' own
measurement of the same tracks, recovery of known inputs from synthetic paper results, the
cross-validation's bookkeeping, and the calibrated() API."""

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp import calibration
from floewarp import experiments as ex
from floewarp.cli import main


def test_tracked_vcol_is_what_the_experiment_toolkit_measures():
    """The kernel's tracked V_col (10-sample fits of 200 Hz tracks before each contact) agrees with
    floewarp.experiments' detection run on the same run's 200 Hz tracks (no noise, no merging):
    the largest to 1e-9 (the same fit of the same samples), the mean over the collisions within
    1 % (the toolkit's detections are matched to the collisions by time), and differs from the
    instantaneous V_col (the bias the calibration has to account for). A fit window one sample
    late moves the mean by 1.2-1.5 % and the largest by up to 0.5 %."""
    cases = floewarp.paper_cases().loc[["a20_f1", "a40_f0.75", "a10_f0.5", "a20_f1.2", "a40_f1"]]
    result = floewarp.simulate(cases, trajectories=True, sample_rate=200.0)
    checked = 0
    for label, row in result.summary.iterrows():
        if not row["n_collisions"]:
            continue
        signal = ex.gap_signal(ex.simulated_tracks(result, label, noise=0.0, seed=0), float(row["s0"]))
        events, _ = ex.detect_collisions(signal, merge_radius=1e-6, options=ex.PAPER_DETECTION)
        truth = result.events[result.events["case"] == label]
        # The toolkit also reports approaches within its 3 mm band that never touch (the paper
        # confirmed contacts on video): take the detection nearest each simulated collision.
        nearest = [int(np.argmin(np.abs(events["t"].to_numpy() - t))) for t in truth["t"]]
        assert np.all(np.abs(events["t"].to_numpy()[nearest] - truth["t"].to_numpy()) < 0.011), label
        measured = events["v_col"].iloc[nearest].mean()
        assert abs(row["v_col_tracked_mean"] / measured - 1) < 0.01, (label, row["v_col_tracked_mean"], measured)
        assert row["v_col_tracked_max"] == pytest.approx(events["v_col"].iloc[nearest].max(), rel=1e-9), label
        assert row["v_col_tracked_max"] >= row["v_col_tracked_mean"]
        checked += 1
    assert checked >= 4
    assert not np.allclose(result.summary["v_col_tracked_mean"].dropna(), result.summary["v_col_mean"].dropna(), rtol=1e-3)


TRUTH = pd.Series({"t_s": 2.0, "beta": 2.0, "phase": 1.0, "c0": np.log10(0.004), "p": 2.0, "q": 0.8, "restitution": 0.8,
                   "K": 0.32, "C": 0.5, "drift": 0.06, "drift_exponent": 2.0, "scattering": 0.02, "scattering_exponent": 2.0})


FREE = ["c0", "p", "restitution"]


@pytest.fixture(scope="module")
def synthetic_calibration():
    observed = calibration.synthetic_observations(TRUTH)
    fixed = {name: TRUTH[name] for name in calibration.NAMES if name not in FREE}
    return observed, calibration.calibrate(population=64, generations=4, observed=observed, seed=1, fixed=fixed)


def test_calibration_recovers_known_inputs(synthetic_calibration):
    """Against the model's own results at known inputs, with the drag law's c0 and p and the
    restitution free and the rest held at their true values (64 particles, 4 generations, about
    2 x 10^4 simulated experiments): each true value lies inside its posterior 90 % interval; the
    posterior reproduces the synthetic results (median discrepancy below a fifth of the prior's
    and below 1, i.e. regimes right and f_col, V_col within their tolerances); the 90 % interval of
    c0 is narrower than the prior's (in decades); the population keeps its size and its effective
    sample size is reported; the held parameters stay held. (These data constrain c0, p and ε
    only jointly: their marginals stay wide, which the study's coverage check quantifies.)"""
    observed, result = synthetic_calibration
    summary = calibration.posterior_summary(result.posterior)
    for name in FREE:
        spec = calibration.PARAMETERS[name]
        value = 10 ** TRUTH[name] if spec.log else TRUTH[name]
        assert summary.loc[name, "q05"] <= value <= summary.loc[name, "q95"], (name, summary.loc[name])
    decades = np.log10(summary.loc["c0", "q95"] / summary.loc["c0", "q05"])
    assert decades < 0.75 * (calibration.PARAMETERS["c0"].high - calibration.PARAMETERS["c0"].low), summary.loc["c0"]
    medians = result.generations["median_distance"].to_numpy()
    assert np.all(np.diff(medians) <= 0) and medians[-1] < min(0.2 * medians[0], 1.0), medians
    assert (result.generations["accepted"].iloc[:-1] == 64).all()
    assert np.all(result.generations["ess"] > 10) and result.cases == len(result.particles) * len(observed)
    held = [name for name in calibration.NAMES if name not in FREE]
    np.testing.assert_array_equal(result.particles[held].to_numpy(), np.tile(TRUTH[held].to_numpy(dtype=float),
                                                                            (len(result.particles), 1)))


def test_abc_smc_weights_keep_an_uninformative_posterior_equal_to_the_prior():
    """With a discrepancy that says nothing (zero for every particle), the posterior must be the
    prior. Later generations' particles come from Gaussian moves kept inside the prior box, which
    crowd the middle; only the importance weights (prior over proposal density, Beaumont et al.
    2009) undo that. The weighted fraction of particles within 10 % of the prior width of either
    bound is the prior's 0.2: within 0.015 averaged over the 13 parameters (the sampling spread
    is about 0.005) and within 0.04 for each; unweighted it is about 0.16. The weighted mean is
    the prior's centre within 3 % of the width."""

    def uninformative(parameters):
        return pd.DataFrame({"particle": np.arange(len(parameters))}), np.zeros((len(parameters), 1))

    result = calibration.calibrate(population=4000, generations=4, seed=3, simulator=uninformative,
                                   observed=pd.DataFrame({"group": [0.0]}, index=["none"]))
    posterior = result.posterior
    weights = posterior["weight"].to_numpy()
    fractions = []
    for name, spec in calibration.PARAMETERS.items():
        unit = (posterior[name].to_numpy() - spec.low) / (spec.high - spec.low)
        edge = (unit < 0.1) | (unit > 0.9)
        fractions.append(np.sum(weights * edge))
        assert abs(fractions[-1] - 0.2) < 0.04, (name, fractions[-1], edge.mean())
        assert abs(np.sum(weights * unit) - 0.5) < 0.03, name
    assert abs(np.mean(fractions) - 0.2) < 0.015, fractions


def test_every_forcing_but_slope_shares_the_slope_calibrations_wave():
    """The wave (t_s, beta, phase) is the basin's, not the floe model's: under the potential and
    pair forcings the calibration holds it at the slope calibration's point estimate and fits the
    floe alone; under the pair forcing the drift and scattering laws are held at zero (its M_d and
    M_s are its table's). With a discrepancy that depends on c0 alone (least at c0 = -2), the free
    c0 is still fitted (weighted median within 0.25 of -2, from a prior of width 3) while every
    held parameter keeps its value exactly; under slope the wave stays free. Contradictory
    holds are refused."""

    def c0_only(parameters):
        d = 100.0 * (parameters["c0"].to_numpy() + 2.0) ** 2
        return pd.DataFrame({"particle": np.arange(len(parameters))}), d[:, None]

    observed = pd.DataFrame({"group": [0.0]}, index=["none"])
    wave = calibration.shared_wave()
    estimate = calibration.point_estimate(calibration.shipped_posterior("slope"))
    assert wave == {name: float(estimate[name]) for name in ("t_s", "beta", "phase")}
    for forcing in ("potential", "pair"):
        posterior = calibration.calibrate(population=300, generations=3, seed=1, simulator=c0_only, observed=observed,
                                          forcing=forcing).posterior
        for name, value in wave.items():
            assert (posterior[name] == value).all(), (forcing, name)
        summary = calibration.posterior_summary(posterior)
        assert abs(np.log10(summary.loc["c0", "median"]) + 2.0) < 0.25, forcing
        assert posterior["K"].std() > 0.01  # the floe's other parameters stay free
        unused = ("drift", "drift_exponent", "scattering", "scattering_exponent")
        if forcing == "pair":
            assert (posterior[list(unused)] == 0.0).all().all()
        else:
            assert posterior["drift"].std() > 0.0
    own = calibration.calibrate(population=100, generations=1, seed=1, simulator=c0_only, observed=observed,
                                forcing="slope").posterior
    assert own["t_s"].std() > 0.5
    with pytest.raises(ValueError, match="'drift'.*pair"):
        calibration.calibrate(population=8, generations=1, simulator=c0_only, observed=observed, forcing="pair",
                              fixed={"drift": 0.05})
    with pytest.raises(ValueError, match="held at 3.0 by 'fixed'"):
        calibration.calibrate(population=8, generations=1, simulator=c0_only, observed=observed, forcing="potential",
                              fixed={"t_s": 3.0})
    with pytest.raises(ValueError, match="option 'wave'"):
        calibration.calibrate(population=8, generations=1, simulator=c0_only, observed=observed, wave="probes")


def test_cross_validation_holds_each_frequency_group_out(synthetic_calibration):
    """Every condition is predicted once with its frequency group left out and once in sample;
    the skill summary reads the table's columns."""
    observed, result = synthetic_calibration
    table = calibration.cross_validate(result)
    assert list(table.index) == list(observed.index)
    assert (table["group"] == observed["frequency"]).all()
    scores = calibration.skill(table)
    assert 0 <= scores["held_out_regime_accuracy"] <= 1 and 0 <= scores["in_sample_regime_accuracy"] <= 1
    # Against its own model's results the in-sample regimes are nearly all right.
    assert scores["in_sample_regime_accuracy"] >= 0.8


def test_calibrated_fills_only_what_the_user_did_not_give():
    """Frequency and amplitude are enough for a test of the paper's set-up; the given columns are
    kept; replicates are posterior draws, case-major, labelled '<label>/<k>'; the point estimate is
    the posterior's particle of smallest distance; the table runs."""
    cases = pd.DataFrame({"frequency": [0.8, 1.2], "amplitude": [0.02, 0.03]}, index=["slow", "fast"])
    point = floewarp.calibrated(cases)
    assert list(point.index) == ["slow", "fast"]
    estimate = calibration.point_estimate(calibration.shipped_posterior())
    np.testing.assert_allclose(point["restitution"], estimate["restitution"])
    np.testing.assert_allclose(point["c_d"], 10 ** estimate["c0"] * np.array([0.8, 1.2]) ** estimate["p"]
                               * (np.array([0.02, 0.03]) / 0.02) ** estimate["q"])
    assert set(calibration.CALIBRATED_COLUMNS) <= set(point.columns)
    kept = floewarp.calibrated(cases.assign(restitution=0.95), replicates=4, seed=2)
    assert list(kept.index) == [f"{label}/{k}" for label in cases.index for k in range(4)]
    assert (kept["restitution"] == 0.95).all()
    np.testing.assert_array_equal(kept["frequency"], np.repeat([0.8, 1.2], 4))
    assert kept["c_d"].nunique() > 1  # draws, not copies
    again = floewarp.calibrated(cases.assign(restitution=0.95), replicates=4, seed=2)
    pd.testing.assert_frame_equal(kept, again)
    summary = floewarp.simulate(kept.assign(duration=10.0)).summary
    assert (summary["status"] == "ok").all() or summary["status"].str.contains("resting").all()
    with pytest.raises(ValueError, match="replicates"):
        floewarp.calibrated(cases, replicates=-1)


def test_every_shipped_calibration_runs_on_the_same_wave():
    """The shipped calibrations share one wave: under "potential" and "pair" calibrated() fills the
    same t_s, beta and phase as under "slope" (the slope calibration's point estimate), each its
    own floe (drag law, restitution, moorings); under "pair" M_d = M_s = 0, the forcing computing
    each disk's drift itself, and the filled table runs with finite drifts as outputs."""
    cases = pd.DataFrame({"frequency": [1.4, 0.8], "amplitude": [0.02, 0.03]}, index=["short", "long"])
    slope = floewarp.calibrated(cases, forcing="slope")
    for forcing in ("potential", "pair"):
        other = floewarp.calibrated(cases, forcing=forcing)
        for name in calibration.WAVE_PARAMETERS:
            np.testing.assert_array_equal(other[name], slope[name])
        assert (other["forcing"] == forcing).all()
        assert not np.allclose(other["c_d"], slope["c_d"])  # a floe of its own
    pair = floewarp.calibrated(cases, forcing="pair")
    assert (pair["M_d"] == 0.0).all() and (pair["M_s"] == 0.0).all()
    summary = floewarp.simulate(pair.assign(duration=15.0)).summary
    assert (summary["status"] == "ok").all()
    assert np.isfinite(summary[["drift_force_1", "drift_force_2"]].to_numpy()).all()


def test_point_estimate_is_the_best_fitting_particle():
    """The point estimate is one particle of the posterior, the one closest to the paper, and it
    fits the paper better than the set of marginal medians (which no particle need be near)."""
    posterior = calibration.shipped_posterior()
    estimate = calibration.point_estimate(posterior)
    best = posterior.loc[posterior["distance"].idxmin()]
    np.testing.assert_array_equal(estimate.to_numpy(), best[list(calibration.NAMES)].to_numpy(dtype=float))
    medians = calibration.posterior_summary(posterior)["median"].copy()
    medians["c0"] = np.log10(medians["c0"])
    observed = calibration.observations()
    both = pd.DataFrame([estimate, medians[list(calibration.NAMES)]])
    d = calibration.discrepancies(calibration.simulate_particles(both, observed), observed, 2).sum(axis=1)
    # The shipped particle's distance is reproduced (same simulation), and beats the medians'.
    assert d[0] == pytest.approx(best["distance"], rel=1e-6)
    assert d[0] < d[1]
    with pytest.raises(ValueError, match="distance"):
        calibration.point_estimate(posterior.drop(columns="distance"))


def test_paper_cases_keep_the_tuned_inputs_and_offer_the_calibrated_ones():
    """paper_cases() keeps its hand-tuned drag and envelope (so validate reproduces the paper as
    before); calibrated_paper_cases() has the same conditions and paper_ columns with the
    calibration's point estimate in every unmeasured input."""
    tuned = floewarp.paper_cases()
    fitted = floewarp.calibrated_paper_cases()
    assert list(fitted.index) == list(tuned.index)
    paper = [c for c in tuned.columns if c.startswith("paper_")]
    pd.testing.assert_frame_equal(fitted[paper], tuned[paper])
    assert "t_s" not in tuned.columns and "c_d" in tuned.columns  # the tuned set: TUNED_DRAG, default envelope
    estimate = calibration.point_estimate(calibration.shipped_posterior())
    np.testing.assert_allclose(fitted["restitution"], estimate["restitution"])
    np.testing.assert_allclose(fitted["t_s"], estimate["t_s"])
    assert not np.allclose(fitted["c_d"], tuned["c_d"])


def test_sweep_draws_replicates_from_the_posterior(tmp_path):
    """floewarp sweep --uncertain posterior: each replicate's unmeasured inputs come from a
    posterior draw (the row is recorded), the drag follows the calibrated law of each cell's
    wave, and a rerun with another posterior would not resume this one (its digest differs)."""
    from floewarp.sweep import SweepConfig, read_cases
    from floewarp.sweep.config import cell_cases

    out = tmp_path / "sweep"
    code = main(["sweep", "--uncertain", "posterior", "--axis", "a_over_s0=0.5,1.5", "--axis", "wavelength_over_D=2.5,5",
                 "--replicates", "3", "--out", str(out), "--no-figures"])
    assert code == 0
    cases = read_cases(out)
    assert len(cases) == 12 and cases["posterior_row"].between(0, len(calibration.shipped_posterior()) - 1).all()
    posterior = calibration.shipped_posterior()
    config = SweepConfig(uncertain="posterior", axes={"a_over_s0": {"values": [0.5, 1.5]}}, replicates=3)
    built = cell_cases(config, 0, 2)
    rows = posterior.iloc[built["paper_posterior_row"].to_numpy()]
    np.testing.assert_allclose(built["restitution"], rows["restitution"])
    np.testing.assert_allclose(built["t_s"], rows["t_s"])
    assert config.digest() != SweepConfig(axes=config.axes, replicates=3).digest()
    # Each cell draws its own particles, from a generator seeded by (seed, cell): the two cells'
    # draws differ, and a cell built alone draws what it drew beside the other.
    picks = built["paper_posterior_row"].to_numpy().reshape(2, 3)
    assert not np.array_equal(picks[0], picks[1])
    np.testing.assert_array_equal(cell_cases(config, 1, 2)["paper_posterior_row"].to_numpy(), picks[1])
    assert main(["sweep", "--uncertain", "posterior", "--uncertain", "K=0.3:0.4", "--out", str(tmp_path / "x")]) == 2


def test_calibrate_command_writes_the_posterior_and_its_checks(tmp_path, capsys):
    """floewarp calibrate with a tiny budget writes the posterior (Parquet), its summary, the
    generations, the cross-validation and the figures, and refuses a bad population."""
    out = tmp_path / "calibration"
    assert main(["calibrate", "--population", "8", "--generations", "2", "--out", str(out)]) == 0
    posterior = pd.read_parquet(out / "posterior.parquet")
    assert set(calibration.NAMES) <= set(posterior.columns) and abs(posterior["weight"].sum() - 1) < 1e-9
    for name in ("posterior_summary.parquet", "generations.parquet", "cross_validation.parquet",
                 "posterior_marginals.png", "posterior_pairs.png", "predictive_checks.png"):
        assert (out / name).stat().st_size > 0, name
    assert main(["calibrate", "--population", "2", "--out", str(out)]) == 2
    assert "population" in capsys.readouterr().err
