"""Tracker exports counted as their authors counted them: the gap convention a Qualisys file
follows (absolute centres or body-local positions), decided per run and never assumed, and the
authors' detection (1 mm contacts, 1-5 mm near contacts confirmed by a jolt of both tracks,
groups split 2 s apart, fits ending and starting at the collision sample)."""

import dataclasses
import numpy as np
import pandas as pd
import pytest

from floewarp import experiments as ex
from floewarp.cli import build_parser, main

RATE = 200.0
DIAMETER, S0 = 0.4, 0.02
FREQUENCY = 1.0  # Hz: the wave frequency the high-pass is tuned to (cutoff 4 Hz)


def _signal(t, x1, x2, s0=S0):
    """A gap_signal table of two disks' displacements along the waves [m]: gap = s0 + x2 − x1."""
    return pd.DataFrame({"time": t, "x1": x1, "x2": x2, "gap": s0 + x2 - x1})


def _vee(t, centre, depth, speed):
    """A displacement [m] that moves at ``speed`` [m/s] for ``depth / speed`` seconds up to ``centre``
    [s] and straight back after it: a sudden reversal, as a disk bounces off the other."""
    reach = depth / speed
    return speed * np.clip(reach - np.abs(t - centre), 0, None)


def _bump(t, centre, depth, width):
    """A smooth displacement [m] of ``depth`` at ``centre`` [s], Gaussian of ``width`` [s]: a slow
    approach that never reverses abruptly."""
    return depth * np.exp(-0.5 * ((t - centre) / width) ** 2)


T = np.arange(0, 12, 1 / RATE)


def test_a_near_contact_counts_only_with_a_jolt_in_both_tracks():
    """Three approaches to a 3 mm gap, inside the 1-5 mm band: at 3 s both disks reverse at once
    (each track jolts: counted); at 6 s only disk 1 reverses against a disk 2 that does not move
    (one jolt: not counted); at 9 s both approach and leave smoothly over a second (no jolt: not
    counted). The causal high-pass confirms the near contact from the sample after the reversal,
    so the collision is at that sample. The paper's 3 mm band, which has no such check, counts all
    three."""
    closing = S0 - 0.003  # each approach closes the gap from 20 mm to 3 mm
    x1 = _vee(T, 3.0, closing / 2, 0.05) + _vee(T, 6.0, closing, 0.1) + _bump(T, 9.0, closing / 2, 0.3)
    x2 = -_vee(T, 3.0, closing / 2, 0.05) - _bump(T, 9.0, closing / 2, 0.3)
    signal = _signal(T, x1, x2)
    assert signal["gap"].min() == pytest.approx(0.003, abs=1e-9)
    events, summary = ex.detect_collisions(signal, frequency=FREQUENCY)
    assert summary["n_collisions"] == 1
    assert events["t"].iloc[0] == pytest.approx(3.0 + 1 / RATE, abs=1e-9)
    hp1, hp2 = (np.abs(ex.jolts(T, x, FREQUENCY)) for x in (x1, x2))
    six, nine = np.abs(T - 6.0) < 0.2, np.abs(T - 9.0) < 0.5
    assert hp1[six].max() > 0.0005 > hp2[six].max()  # the one-track jolt is real, and alone
    assert max(hp1[nine].max(), hp2[nine].max()) < 0.0005
    _, paper = ex.detect_collisions(signal, options=ex.PAPER_DETECTION)
    assert paper["n_collisions"] == 3


@pytest.mark.parametrize("separation, collisions", [(1.9, 1), (2.1, 2)])
def test_contact_samples_split_into_collisions_more_than_two_seconds_apart(separation, collisions):
    """Two touches (the gap to 0.5 mm, then to 0 mm) whose contact samples (gap ≤ 1 mm, about 4
    samples each) lie 1.9 s apart are one group, so one collision, at the sample of its smallest
    gap (the second touch); 2.1 s apart they are two. f_col is 1 / the mean interval."""
    first, second = 3.0, 3.0 + separation
    x1 = _vee(T, first, (S0 - 0.0005) / 2, 0.1) + _vee(T, second, S0 / 2, 0.1)
    x2 = -_vee(T, first, (S0 - 0.0005) / 2, 0.1) - _vee(T, second, S0 / 2, 0.1)
    signal = _signal(T, x1, x2)
    events, summary = ex.detect_collisions(signal, frequency=FREQUENCY)
    assert summary["n_collisions"] == collisions
    smallest = signal["time"].iloc[int(np.argmin(signal["gap"]))]
    assert events["t"].iloc[-1] == smallest == pytest.approx(second, abs=0.5 / RATE)
    assert events["gap_min"].iloc[-1] == pytest.approx(0.0, abs=1e-12)
    if collisions == 2:
        assert events["t"].iloc[0] == pytest.approx(first, abs=0.5 / RATE)
        assert summary["f_col"] == pytest.approx(1 / separation, rel=1e-3)


@pytest.mark.parametrize("restitution", [1.0, 0.5])
def test_collision_speeds_from_fits_ending_and_starting_at_the_contact(restitution):
    """Disks closing at 0.08 m/s each while decelerating at 0.5 m/s², and leaving at ε × 0.08 m/s
    with the same deceleration. A linear fit of a parabola over evenly spaced samples has the
    slope of its midpoint, so the 10-sample fit ending at the contact sample gives each disk's
    speed 4.5 samples before it, and the fit starting there its speed 4.5 samples after:
    V_col = 0.08 + 0.5 × 4.5 dt, the speed after ε × 0.08 − 0.5 × 4.5 dt (to 1e-9), and the
    restitution their ratio."""
    speed, deceleration, centre, dt = 0.08, 0.5, 4.0, 1 / RATE
    tau = np.clip(T - centre, -0.1, 0.1)  # 0.1 s either side; at rest beyond
    x1 = np.where(tau <= 0, speed * tau - 0.5 * deceleration * tau**2,
                  -restitution * speed * tau + 0.5 * deceleration * tau**2)
    signal = _signal(T, x1, -x1, s0=0.0)
    events, _ = ex.detect_collisions(signal, frequency=FREQUENCY)
    assert len(events) == 1 and events["t"].iloc[0] == pytest.approx(centre, abs=1e-9)
    before, after = speed + deceleration * 4.5 * dt, restitution * speed - deceleration * 4.5 * dt
    assert events["v_col"].iloc[0] == pytest.approx(before, rel=1e-9)
    assert events["v_col_after"].iloc[0] == pytest.approx(after, rel=1e-9)
    assert events["restitution"].iloc[0] == pytest.approx(after / before, rel=1e-9)


def test_the_authors_method_needs_the_wave_frequency():
    """The high-pass is tuned to the wave: without its frequency the authors' method is refused
    (rather than guessed), and a cutoff above the tracker's Nyquist frequency is named."""
    signal = _signal(T, np.zeros_like(T), np.zeros_like(T))
    with pytest.raises(ValueError, match="needs the wave frequency"):
        ex.detect_collisions(signal)
    with pytest.raises(ValueError, match="Nyquist"):
        ex.detect_collisions(signal, frequency=30.0)


def _run_tracks(convention):
    """A run's tracker positions [m] per body in one convention: both disks surge 15 mm at 1 Hz,
    and bounce off each other (0.1 m/s each) at 3, 6.5 and 10 s. Absolute centres: the tracker's
    origin 1.2 m up-wave of disk 1. Body-local: each body defined where it rested, disk 2 1.5 mm
    nearer disk 1 since then, so the bodies rest 1.5 mm apart at the first frame."""
    ramp = np.clip((T - 1.5) / 1.0, 0, 1)
    surge = 0.015 * ramp * np.sin(2 * np.pi * FREQUENCY * T)
    bounce = sum(_vee(T, c, (S0 - 0.0015) / 2, 0.1) for c in (3.0, 6.5, 10.0))
    centre_1, centre_2 = surge + bounce, DIAMETER + S0 - 0.0015 + surge - bounce
    if convention == "centres":
        return {"Ice 2 V2": 1.2 + centre_1, "Ice 3": 1.2 + centre_2}
    if convention == "body_local":
        return {"Ice 2 V2": centre_1, "Ice 3": centre_2 - (DIAMETER + S0)}
    return {"Ice 2 V2": centre_1, "Ice 3": centre_2 - (DIAMETER + S0) + 0.040}  # fits neither


def _campaign(tmp_path, conventions):
    rows = []
    for convention in conventions:
        ex.write_qtm_tsv(tmp_path / f"{convention}.tsv", T, _run_tracks(convention))
        rows.append({"run": convention, "tracks": f"{convention}.tsv", "frequency": FREQUENCY, "amplitude": 0.015, "s0": S0})
    pd.DataFrame(rows).to_csv(tmp_path / "runsheet.csv", index=False)
    return pd.read_csv(tmp_path / "runsheet.csv")


def test_both_conventions_through_the_reader_give_the_same_collisions(tmp_path):
    """The same run written as absolute centres and as body-local positions, through the real QTM
    writer and reader: each is recognised (gap_convention), both give the same three collisions at
    the same times (within one sample) and V_col (within 1 %), and the same initial gap, 18.5 mm
    (the run sheet's 20 mm less the drift since the bodies were defined)."""
    sheet = _campaign(tmp_path, ["centres", "body_local"])
    table = ex.analyze_runs(sheet, tmp_path).set_index("run")
    assert list(table["gap_convention"]) == ["centres", "body_local"]
    assert table["rest_distance"]["centres"] == pytest.approx(DIAMETER + S0 - 0.0015, abs=2e-6)
    assert table["rest_distance"]["body_local"] == pytest.approx(0.0015, abs=2e-6)
    np.testing.assert_allclose(table["initial_gap"], 0.0185, atol=2e-6)
    assert (table["n_collisions"] == 3).all()
    assert table["t_first"]["centres"] == pytest.approx(table["t_first"]["body_local"], abs=1 / RATE)
    assert table["v_col_mean"]["centres"] == pytest.approx(table["v_col_mean"]["body_local"], rel=0.01)
    assert table["v_col_mean"]["centres"] == pytest.approx(0.1, rel=0.02)
    # Read in the wrong convention, each file is nonsense: a body-local file as centres is one
    # long contact; a centres file as body-local never closes.
    forced = {g: ex.analyze_runs(sheet, tmp_path, options=ex.DEFAULT_DETECTION.replace(gap_from=g)).set_index("run")
              for g in ("centres", "body_local")}
    assert forced["centres"]["initial_gap"]["body_local"] == pytest.approx(-DIAMETER + 0.0015, abs=1e-5)
    assert forced["body_local"]["n_collisions"]["centres"] == 0


def test_the_rest_distance_is_a_median_over_still_water():
    """A tracker glitch in the first frame (disk 2 read 15 mm off, a marker swapped for one
    frame) does not decide the convention: the rest distance is the median over the first second,
    1.5 mm, and the run is body-local; the glitch stays in that one sample of the gap."""
    positions = _run_tracks("body_local")
    positions["Ice 3"] = positions["Ice 3"].copy()
    positions["Ice 3"][0] += 0.015
    frames = [pd.DataFrame({"frame": np.arange(1, len(T) + 1), "time": T, "body": body, "x": x})
              for body, x in positions.items()]
    tracks = pd.concat(frames, ignore_index=True)
    tracks.attrs["bodies"] = list(positions)
    signal = ex.gap_signal(tracks, S0)
    assert signal.attrs["gap_convention"] == "body_local"
    assert signal.attrs["rest_distance"] == pytest.approx(0.0015, abs=1e-12)
    assert signal.attrs["initial_gap"] == pytest.approx(S0 - 0.0015 + 0.015, abs=1e-12)
    np.testing.assert_allclose(signal["gap"].iloc[1:20], S0 - 0.0015, atol=1e-12)


def test_a_rest_distance_that_fits_neither_convention_is_refused(tmp_path, capsys):
    """Bodies resting 38.5 mm apart (far from D + s0 = 420 mm, and far above the few mm of
    body-local files) are refused: the message names the run, both distances and the --gap-from
    override, and nothing is analysed; from the shell, one line and exit 2. Choosing the
    convention analyses it."""
    sheet = _campaign(tmp_path, ["body_local", "neither"])
    with pytest.raises(ex.GapConventionError, match=r"run neither: .*38\.5 mm apart.*381\.5 mm from D \+ s0 = "
                                                    r"420\.0 mm.*38\.5 mm from 0.*--gap-from"):
        ex.analyze_runs(sheet, tmp_path)
    code = main(["analyze", str(tmp_path / "runsheet.csv"), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert code == 2 and "run neither" in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()
    table = ex.analyze_runs(sheet, tmp_path, options=ex.DEFAULT_DETECTION.replace(gap_from="first_frame"))
    assert list(table["gap_convention"]) == ["first_frame", "first_frame"]


def test_the_shipped_campaign_is_body_local_and_counts_what_was_simulated(tmp_path):
    """The example campaign is written as real exports are, body-local (bodies a few mm apart at
    rest): the defaults detect that convention for every run and count exactly the collisions of
    the simulations the runs were made from (the run sheet's simulated_collisions); read as absolute
    centres it is refused."""
    sheet = pd.read_csv(ex.example_campaign(tmp_path))
    table = ex.analyze_runs(sheet, tmp_path)
    assert (table["gap_convention"] == "body_local").all()
    assert (table["rest_distance"] < 0.005).all()
    assert list(table["n_collisions"]) == list(sheet["simulated_collisions"])
    assert list(table["regime"]) == ["II", "I", "II"]
    np.testing.assert_allclose(table["restitution_mean"].dropna(), 1.0, atol=0.05)  # the simulations' ε = 1


def test_every_detection_threshold_is_in_the_help_with_its_unit(capsys):
    """`floewarp analyze --help` lists every DetectionOptions field as a flag, with its default;
    each length threshold names its unit."""
    with pytest.raises(SystemExit):
        build_parser().parse_args(["analyze", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for field in dataclasses.fields(ex.DetectionOptions):
        assert "--" + field.name.replace("_", "-") in text, field.name
    for name in ("contact_gap", "near_gap", "jolt", "eps", "rest_window", "merge_radius"):
        assert ex.DetectionOptions.HELP[name].endswith(("[m]", "[s]")), name
