"""Measurement toolkit (work in progress for the analysis of tracked runs): readers, FFT surge,
envelope fit and the collision detection of Sec. II C on synthetic signals."""

import math

import numpy as np
import pandas as pd
import pytest

from floewarp import experiments as ex
from floewarp.cli import build_parser


@pytest.fixture()
def motion():
    t = np.arange(0, 20, 0.005)
    x1 = 0.01 * np.sin(2 * np.pi * t)
    x2 = 0.42 + 0.01 * np.sin(2 * np.pi * t - 0.5)
    return t, x1, x2


def test_qtm_reader_round_trips_and_survives_bad_lines(tmp_path, motion):
    """The QTM 6D TSV writer's file reads back to the same positions (mm -> m); CRLF, lost frames,
    a body named without columns and a truncated last line are survived and reported."""
    t, x1, x2 = motion
    path = ex.write_qtm_tsv(tmp_path / "run.tsv", t, {"Disk1": x1, "Disk2": x2}, crlf=True, lost_frames=[3, 50],
                            truncate_last=True, extra_bodies=["Marker"])
    with pytest.warns(ex.MeasurementWarning, match="holds 3999 of the 4000 frames"):
        tracks = ex.read_qtm_tsv(path)
    assert tracks.attrs["frequency"] == 200 and tracks.attrs["missing_bodies"] == ["Marker"]
    assert len(tracks.attrs["warnings"]) == 2 and "truncated" in tracks.attrs["warnings"][0]
    assert tracks.attrs["frames_read"] == 3999 and tracks.attrs["layout"] == "separated"
    disk1 = tracks[tracks["body"] == "Disk1"].reset_index(drop=True)
    assert len(disk1) == len(t) - 1
    assert disk1.loc[[3, 50], "x"].isna().all()
    good = disk1["x"].notna()
    # QTM writes millimetres with 3 decimals: a resolution of 1 µm.
    np.testing.assert_allclose(disk1.loc[good, "x"], x1[: len(disk1)][good], atol=5.1e-7)
    np.testing.assert_allclose(disk1["time"], t[: len(disk1)], atol=1e-5)


def test_qtm_reader_names_file_line_and_field(tmp_path, motion):
    """A non-numeric cell is refused with the file, its line number and the field."""
    t, x1, x2 = motion
    path = ex.write_qtm_tsv(tmp_path / "bad.tsv", t[:20], {"Disk1": x1[:20], "Disk2": x2[:20]})
    lines = path.read_text().split("\n")
    fields = lines[15].split("\t")
    fields[2] = "abc"
    lines[15] = "\t".join(fields)
    path.write_text("\n".join(lines))
    with pytest.raises(ex.MeasurementFileError, match=r"bad.tsv:16: field 'Disk1 X' is 'abc'"):
        ex.read_qtm_tsv(path)
    (tmp_path / "empty.tsv").write_text("hello\n")
    with pytest.raises(ex.MeasurementFileError, match="header lacks"):
        ex.read_qtm_tsv(tmp_path / "empty.tsv")


def test_probe_reader_round_trips_with_calibration(tmp_path):
    """Probe volts read back to elevation = (V − zero) × gain [mm/V], in metres, CRLF or not."""
    t = np.arange(0, 5, 0.01)
    eta = {"Ch0_Incident": 0.02 * np.sin(2 * np.pi * t), "Ch1_Transmitted": 0.01 * np.cos(2 * np.pi * t)}
    for crlf in (False, True):
        path = ex.write_probes(tmp_path / f"p{crlf}.txt", t, eta, crlf=crlf)
        table = ex.read_probes(path)
        for channel, values in eta.items():
            # Volts with 6 decimals at 20-21 mm/V: a resolution of about 1e-8 m.
            np.testing.assert_allclose(table[table["channel"] == channel]["elevation"], values, atol=1.1e-8)
        assert table.attrs["gain"]["Ch1_Transmitted"] == 21.0


def test_fft_surge_of_a_pure_sinusoid_is_exact():
    """A pure sinusoid's FFT surge amplitude and phase are exact (whole periods, one bin)."""
    t = np.arange(0, 60, 0.005)
    amplitude, phase = ex.surge(t, 0.3 + 0.0123 * np.cos(2 * np.pi * 0.8 * t - 1.1), 0.8, 20.0, 55.0)
    assert amplitude == pytest.approx(0.0123, rel=1e-12)
    assert phase == pytest.approx(1.1, abs=1e-9)
    assert ex.relative_surge(0.01, 0.0, 0.01, math.pi) == pytest.approx(0.02)


def test_envelope_fit_recovers_alpha_beta_phase():
    """Fitting â(t) sin(−ωt + φ), â = α t^β, to a noisy synthetic probe record recovers the
    amplitude within 0.5 %, t_s within 2 %, β within 3 % and φ within 0.01 rad."""
    t = np.arange(0, 30, 0.01)
    truth = dict(amplitude=0.0172, t_s=4.0, beta=1.7, phase=1.1)
    eta = ex.envelope_model(t, frequency=1.0, **truth) + 2e-4 * np.random.default_rng(0).standard_normal(len(t))
    fit = ex.fit_envelope(t, eta, 1.0, t_end=20.0)
    assert fit["amplitude"] == pytest.approx(truth["amplitude"], rel=0.005)
    assert fit["t_s"] == pytest.approx(truth["t_s"], rel=0.02)
    assert fit["beta"] == pytest.approx(truth["beta"], rel=0.03)
    assert fit["phase"] == pytest.approx(truth["phase"], abs=0.01)
    # α of â = α t^β: the truth is a_m / t_s^β = 0.0172 / 4^1.7; errors in t_s and β largely cancel in it.
    assert fit.alpha == pytest.approx(0.0172 / 4.0**1.7, rel=0.03)
    assert set(fit) == {"amplitude", "t_s", "beta", "phase"} and 1e-4 < fit.rms < 3e-4  # the added noise is 2e-4 m


def test_detection_merges_noise_and_measures_velocities():
    """Synthetic approaches: each V-shaped contact gives one event (noise crossings within 2 s are
    merged, Sec. II C) at the contact sample, with V_col = ½|V1 − V2| from the 10-sample fits."""
    t = np.arange(0, 30, 0.005)
    contacts = [5.0, 12.0, 19.0, 26.0]
    x1 = np.zeros_like(t)
    x2 = np.zeros_like(t)
    for tc in contacts:
        near = np.abs(t - tc) < 1.0
        x1[near] += 0.05 * (1 - np.abs(t[near] - tc))   # disk 1 approaches at 0.05 m/s and returns
        x2[near] -= 0.05 * (1 - np.abs(t[near] - tc))
    noise = 2e-4 * np.random.default_rng(1).standard_normal((2, len(t)))
    signal = pd.DataFrame({"time": t, "x1": x1 + noise[0], "x2": x2 + noise[1]})
    signal["gap"] = 0.1 + signal["x2"] - signal["x1"]
    events, summary = ex.detect_collisions(signal, eps=0.003, options=ex.PAPER_DETECTION)
    assert summary["n_collisions"] == 4 and summary["regime"] == "II"
    np.testing.assert_allclose(events["t"], contacts, atol=0.02)
    np.testing.assert_allclose(events["v_col"], 0.05, rtol=0.15)  # 0.2 mm noise: ~9 % error per 10-sample slope
    assert summary["f_col"] == pytest.approx(3 / 21, rel=0.01)


@pytest.fixture(scope="module")
def simulated_paper_runs():
    import floewarp

    cases = floewarp.paper_cases()
    return cases, floewarp.simulate(cases, trajectories=True, sample_rate=200.0)


def _score(cases, result, method, noise):
    same, found, errors = 0, [], []
    for label in cases.index:
        truth = result.events[result.events["case"] == label]
        signal = ex.gap_signal(ex.simulated_tracks(result, label, noise=noise, seed=3), 0.02,
                               options=ex.DetectionOptions(pitched_edges=True))
        events, _ = ex.detect_collisions(signal, method=method)
        same += len(events) == len(truth)
        for t, v in zip(truth["t"], truth["v_col"]):
            distance = np.abs(events["t"].to_numpy() - t) if len(events) else np.array([np.inf])
            j = int(np.argmin(distance))
            found.append(distance[j] <= 0.01)
            if distance[j] <= 0.01:
                errors.append(abs(events["v_col"].iloc[j] / v - 1))
    return same, float(np.mean(found)), float(np.median(errors))


def test_detection_recovers_simulated_runs(simulated_paper_runs):
    """The 22 paper runs simulated, sampled at 200 Hz (pitched edges from the model's pitch):
    noise-free, the apex detection recovers every run's collision count and every collision
    within 10 ms (two samples); with 0.5 mm tracker noise, 20 of 22 counts and ≥ 95 % within
    10 ms. The 10-sample regressions lag the contact by 25 ms, so V_col is off by a median 6–9 %."""
    cases, result = simulated_paper_runs
    same, found, error = _score(cases, result, "apex", 0.0)
    assert same == 22 and found == 1.0 and error < 0.10
    same, found, error = _score(cases, result, "apex", 0.0005)
    assert same >= 20 and found >= 0.95 and error < 0.12


def test_paper_threshold_alone_counts_near_misses(simulated_paper_runs):
    """The paper's ε band without its video check counts approaches closer than 3 mm that never
    touch: on the noise-free simulated runs it gets fewer counts right than the apex test."""
    cases, result = simulated_paper_runs
    paper, _, _ = _score(cases, result, "paper", 0.0)
    apex, _, _ = _score(cases, result, "apex", 0.0)
    assert paper < apex == 22


def test_analyze_cli_measured_beside_simulated(tmp_path):
    """`floewarp analyze RUNSHEET --simulate` reads tracks and probes, fits the envelope, detects the
    collisions and writes measured and sim_ columns; the gap figure is drawn."""
    import floewarp
    from floewarp.cli import main

    case = pd.DataFrame({"frequency": [1.0], "amplitude": [0.0172], "t_s": [3.0], "beta": [1.5], "phase": [0.4]}, index=["r1"])
    result = floewarp.simulate(case, trajectories=True, sample_rate=200.0)
    tracks = ex.simulated_tracks(result, "r1")
    t = tracks[tracks["body"] == "Disk1"]["time"].to_numpy()
    ex.write_qtm_tsv(tmp_path / "r1.tsv", t, {"Disk1": tracks[tracks["body"] == "Disk1"]["x"].to_numpy(),
                                               "Disk2": tracks[tracks["body"] == "Disk2"]["x"].to_numpy()})
    probe_t = np.arange(0, 60, 0.01)
    ex.write_probes(tmp_path / "r1_probe.txt", probe_t, {"Ch0_Incident": ex.envelope_model(probe_t, 0.0172, 3.0, 1.5, 0.4, 1.0)})
    pd.DataFrame({"run": ["r1"], "tracks": ["r1.tsv"], "probes": ["r1_probe.txt"], "frequency": [1.0],
                  "amplitude": [0.0172], "s0": [0.02]}).to_csv(tmp_path / "sheet.csv", index=False)
    assert main(["analyze", str(tmp_path / "sheet.csv"), "--simulate", "--out", str(tmp_path / "out"), "--figure", "r1"]) == 0
    table = pd.read_parquet(tmp_path / "out" / "runs.parquet")
    row = table.iloc[0]
    assert row["fit_t_s"] == pytest.approx(3.0, rel=0.02) and row["fit_beta"] == pytest.approx(1.5, rel=0.03)
    assert row["n_collisions"] == row["sim_n_collisions"] == result.summary.loc["r1", "n_collisions"]
    expected = "I" if row["n_collisions"] == 0 else ("III" if row["n_collisions"] <= 3 else "II")  # Sec. II D
    assert row["regime"] == row["sim_regime"] == expected
    assert (tmp_path / "out" / "gap_r1.png").exists()


def test_mirrored_tracks_read_against_the_waves_give_the_same_gap_and_events(simulated_paper_runs):
    """A tracker whose x axis points against the waves records every x as −x. Read with
    direction = −1, such mirrored tracks give the same gap signal (to round-off) and the same
    collisions (times and V_col) as the original tracks read with direction = +1. The gap of
    absolute centres, |x2 − x1| − D, does not depend on the direction; that of body-local
    positions, s0 + d (x2 − x1), does: read with the wrong direction, the disks seem to move
    apart as they approach."""
    cases, result = simulated_paper_runs
    for label in ("a20_f1", "a40_f0.5"):
        original = ex.simulated_tracks(result, label, direction=1)
        mirrored = ex.simulated_tracks(result, label, direction=-1)
        np.testing.assert_allclose(mirrored["x"], -original["x"], rtol=0, atol=0)
        forward = ex.gap_signal(original, 0.02, direction=1)
        backward = ex.gap_signal(mirrored, 0.02, direction=-1)
        np.testing.assert_allclose(backward["gap"], forward["gap"], rtol=0, atol=1e-15)
        np.testing.assert_allclose(backward[["x1", "x2"]], forward[["x1", "x2"]], rtol=0, atol=1e-15)
        events_forward, summary_forward = ex.detect_collisions(forward, method="apex")
        events_backward, summary_backward = ex.detect_collisions(backward, method="apex")
        assert summary_forward["n_collisions"] == summary_backward["n_collisions"] > 0
        pd.testing.assert_frame_equal(events_forward, events_backward)
        assert forward.attrs["gap_convention"] == backward.attrs["gap_convention"] == "centres"
        np.testing.assert_array_equal(ex.gap_signal(mirrored, 0.02, direction=1)["gap"], backward["gap"])
        local = mirrored.assign(x=np.where(mirrored["body"] == "Disk2", mirrored["x"] + 0.42, mirrored["x"]))
        right = ex.gap_signal(local, 0.02, direction=-1)
        assert right.attrs["gap_convention"] == "body_local"
        np.testing.assert_allclose(right["gap"], forward["gap"], rtol=0, atol=1e-12)
        wrong = ex.gap_signal(local, 0.02, direction=1)
        assert np.abs(wrong["gap"] - forward["gap"]).max() > 0.01


def _tracks(t, x1, x2, bodies=("Disk1", "Disk2")):
    """Tracker tracks (the tidy table ``read_qtm_tsv`` returns) of two bodies at positions x1, x2 [m]."""
    frames = [pd.DataFrame({"frame": np.arange(1, len(t) + 1), "time": t, "body": body, "x": x})
              for body, x in zip(bodies, (x1, x2))]
    tracks = pd.concat(frames, ignore_index=True)
    tracks.attrs["bodies"] = list(bodies)
    return tracks


def _contacts(t, times, speed, rest_gap=0.02, diameter=0.4):
    """Disk centres [m] whose closest edges start ``rest_gap`` apart and close to contact at each
    of ``times``: each disk moves towards the other at ``speed`` [m/s] for 0.1 s before and back
    after (a V of the gap reaching zero), as a head-on elastic collision looks in a track."""
    x1 = np.zeros_like(t)
    x2 = np.full_like(t, diameter + rest_gap)
    reach = rest_gap / (2 * speed)
    for tc in times:
        near = np.abs(t - tc) < reach
        x1[near] += speed * (reach - np.abs(t[near] - tc))
        x2[near] -= speed * (reach - np.abs(t[near] - tc))
    return x1, x2


CONTACT_TIMES = [3.0, 9.0, 15.0, 21.0]
GAP_CHOICES = dict(first_frame=ex.PAPER_DETECTION.replace(gap_from="first_frame"), tracker=ex.PAPER_DETECTION)


def test_a_record_started_mid_surge_keeps_its_gap_from_the_tracker():
    """Four contacts and a near miss that closes to 6 mm (the disks never touch there), in a record
    whose first frame is taken mid-surge: both disks surge 30 mm, and their gap, 29 mm at the first
    frame, closes to its 20 mm rest (the run sheet's s0) within a few seconds. The gap from the
    tracker's positions (Eq. 2, the paper's) counts the four contacts exactly, at their times, and
    reports the 29 mm initial gap; the gap from s0 and the first frame is 9 mm short throughout
    and counts the near miss as a fifth collision."""
    t = np.arange(0, 24, 0.005)
    x1, x2 = _contacts(t, CONTACT_TIMES, 0.1)
    x1 += 0.2 * np.clip(0.07 - np.abs(t - 12.0), 0, None)  # the gap dips from 20 to 6 mm and opens again
    common = 0.03 * np.sin(2 * np.pi * t + 1.0)
    tracks = _tracks(t, x1 + common, x2 + common + 0.009 * np.exp(-t / 0.5))
    tracker = ex.gap_signal(tracks, s0=0.02)
    assert tracker.attrs["initial_gap"] == pytest.approx(0.029, abs=1e-12)
    assert tracker.attrs["gap_convention"] == "centres"
    events, summary = ex.detect_collisions(tracker, options=ex.PAPER_DETECTION)
    assert summary["n_collisions"] == 4
    np.testing.assert_allclose(events["t"], CONTACT_TIMES, atol=0.006)
    _, offset = ex.detect_collisions(ex.gap_signal(tracks, s0=0.02, options=GAP_CHOICES["first_frame"]),
                                     options=ex.PAPER_DETECTION)
    assert offset["n_collisions"] == 5


def test_a_burst_of_lost_frames_at_a_contact_is_bridged():
    """The tracker loses disk 2 for 9 frames (45 ms) at the third of four contacts, which close at
    0.2 m/s (V_col = 0.1 m/s). Bridged (each body's lost frames interpolated in time, the default),
    the gap still reaches 2.5 mm there, inside the 3 mm band, and all four contacts count, at their
    times; dropped (rows with a lost body left out), the nearest kept frames lie 5 mm apart and
    that contact is missed. The contacts away from the burst keep their V_col within 1 %."""
    t = np.arange(0, 24, 0.005)
    x1, x2 = _contacts(t, CONTACT_TIMES, 0.1, rest_gap=0.05)
    lost = np.abs(t - CONTACT_TIMES[2]) <= 0.0201
    tracks = _tracks(t, x1, np.where(lost, np.nan, x2))
    bridged = ex.gap_signal(tracks, s0=0.05)
    assert bridged.attrs["frames_bridged"] == lost.sum() == 9 and len(bridged) == len(t)
    events, summary = ex.detect_collisions(bridged, options=ex.PAPER_DETECTION)
    assert summary["n_collisions"] == 4
    np.testing.assert_allclose(events["t"], CONTACT_TIMES, atol=0.006)
    away = (events["t"] - CONTACT_TIMES[2]).abs() > 1
    np.testing.assert_allclose(events.loc[away, "v_col"], 0.1, rtol=0.01)
    dropped = ex.gap_signal(tracks, s0=0.05, options=ex.DetectionOptions(lost_frames="drop"))
    assert len(dropped) == len(t) - 9
    _, missed = ex.detect_collisions(dropped, options=ex.PAPER_DETECTION)
    assert missed["n_collisions"] == 3


def test_tracker_jitter_is_not_taken_into_the_gap_of_the_whole_record():
    """Uniform tracker jitter of ±0.5 mm on each disk, four contacts at V_col = 0.05 m/s and a 1 s
    hover of the disks 4.5 mm apart: the jitter moves any one gap sample by at most 1 mm, so the
    tracker's gap (the default) never enters the 3 mm band during the hover and counts the four
    contacts, each V_col within 30 % (10-sample fits of jittered samples). With the gap from the
    first frame, that frame's jitter (here its worst case, −0.5 mm on disk 1 and +0.5 mm on disk
    2) shortens every gap of the record by 1 mm, and the hover's samples dip into the band: a
    fifth collision."""
    t = np.arange(0, 24, 0.005)
    x1, x2 = _contacts(t, CONTACT_TIMES, 0.05)
    x1 += 0.0155 * np.clip((0.7 - np.abs(t - 12.0)) / 0.2, 0, 1)  # closest edges 4.5 mm apart for 1 s
    jitter = np.random.default_rng(7).uniform(-0.0005, 0.0005, (2, len(t)))
    jitter[:, 0] = (-0.0005, 0.0005)
    tracks = _tracks(t, x1 + jitter[0], x2 + jitter[1])
    events, summary = ex.detect_collisions(ex.gap_signal(tracks, s0=0.02), options=ex.PAPER_DETECTION)
    assert summary["n_collisions"] == 4
    np.testing.assert_allclose(events["t"], CONTACT_TIMES, atol=0.011)
    np.testing.assert_allclose(events["v_col"], 0.05, rtol=0.3)
    _, shifted = ex.detect_collisions(ex.gap_signal(tracks, s0=0.02, options=GAP_CHOICES["first_frame"]),
                                      options=ex.PAPER_DETECTION)
    assert shifted["n_collisions"] == 5


def test_detection_choices_are_options_with_the_authors_defaults():
    """Each detection choice is an option of DetectionOptions. The defaults are the authors' own
    analysis: the gap convention decided per run, lost frames bridged, in-plane edges, and their
    method (1 mm contacts, 1-5 mm near contacts confirmed by a 0.5 mm jolt of both tracks through a
    third-order high-pass at 4 f, groups split 2 s apart, 10-sample fits); PAPER_DETECTION is Sec.
    II C as written (a 3 mm band, merged within 2 s). `floewarp analyze` takes every option with
    the same default (by construction), and an option outside its range is refused, naming it."""
    default = ex.DetectionOptions()
    assert (default.gap_from, default.lost_frames, default.pitched_edges, default.method) == ("auto", "bridge", False, "authors")
    assert (default.contact_gap, default.near_gap, default.jolt, default.highpass_order, default.highpass_cutoff,
            default.merge_radius, default.fit_samples) == (0.001, 0.005, 0.0005, 3, 4.0, 2.0, 10)
    paper = ex.PAPER_DETECTION
    assert (paper.eps, paper.merge_radius, paper.fit_samples, paper.method) == (0.003, 2.0, 10, "paper")
    args = build_parser().parse_args(["analyze", "sheet.csv"])
    import dataclasses
    for field in dataclasses.fields(ex.DetectionOptions):
        assert getattr(args, field.name) == getattr(default, field.name), field.name
    args = build_parser().parse_args(["analyze", "sheet.csv", "--jolt", "0.001", "--highpass-order", "2", "--gap-from", "body_local"])
    assert (args.jolt, args.highpass_order, args.gap_from) == (0.001, 2, "body_local")
    for bad, fragment in ((dict(gap_from="origin"), "'gap_from'"), (dict(gap_from="tracker"), "now 'centres'"),
                          (dict(lost_frames="guess"), "'lost_frames'"), (dict(eps=-0.001), "'eps'"),
                          (dict(fit_samples=1), "'fit_samples'"), (dict(jolt=-1e-3), "'jolt'"),
                          (dict(near_gap=0.0005), "'near_gap'"), (dict(highpass_order=0), "'highpass_order'"),
                          (dict(method="video"), "'method'")):
        with pytest.raises(ValueError, match=fragment):
            ex.DetectionOptions(**bad)
