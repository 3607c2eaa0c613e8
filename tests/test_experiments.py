"""Measurement toolkit (work in progress for the analysis of tracked runs): readers, FFT surge,
envelope fit and the collision detection of Sec. II C on synthetic signals."""

import math

import numpy as np
import pandas as pd
import pytest

from floewarp import experiments as ex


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
    tracks = ex.read_qtm_tsv(path)
    assert tracks.attrs["frequency"] == 200 and tracks.attrs["missing_bodies"] == ["Marker"]
    assert len(tracks.attrs["warnings"]) == 1 and "truncated" in tracks.attrs["warnings"][0]
    disk1 = tracks[tracks["body"] == "Disk1"].reset_index(drop=True)
    assert len(disk1) == len(t) - 1
    assert disk1.loc[[3, 50], "x"].isna().all()
    good = disk1["x"].notna()
    np.testing.assert_allclose(disk1.loc[good, "x"], x1[: len(disk1)][good], atol=1e-7)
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
            np.testing.assert_allclose(table[table["channel"] == channel]["elevation"], values, atol=1e-8)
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
    assert fit["alpha"] == pytest.approx(fit["amplitude"] / fit["t_s"] ** fit["beta"])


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
    events, summary = ex.detect_collisions(signal, eps=0.003)
    assert summary["n_collisions"] == 4 and summary["regime"] == "II"
    np.testing.assert_allclose(events["t"], contacts, atol=0.02)
    np.testing.assert_allclose(events["v_col"], 0.05, rtol=0.15)  # 0.2 mm noise: ~9 % error per 10-sample slope
    assert summary["f_col"] == pytest.approx(3 / 21, rel=0.01)
