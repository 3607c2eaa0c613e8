"""Measurement toolkit: tracked disks and wave probes in, the tables ``simulate`` writes out.

Readers for Qualisys Track Manager 6DOF TSV exports and for wave-probe ASCII files, the
paper's collision detection (Sec. II C), surge, relative surge and drift (Sec. II B, E), and
the fit of the transient wave envelope (Sec. III A) whose result ``simulate`` takes directly:

    envelope = floewarp.experiments.fit_envelope(probes_time, probes_elevation, frequency=1.0)
    result = floewarp.simulate(pd.DataFrame([{"frequency": 1.0, **envelope}]))

All outputs are SI: m, s, rad.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd

from .engine import collision_frequency, regime_of

QTM_REQUIRED = ("NO_OF_FRAMES", "FREQUENCY", "NO_OF_BODIES", "BODY_NAMES", "DATA_INCLUDED")
QTM_FIELDS = ("X", "Y", "Z", "Roll", "Pitch", "Yaw", "Residual") + tuple(f"Rot[{i}]" for i in range(9))
TRACK_COLUMNS = ("frame", "time", "body", "x", "y", "z", "roll", "pitch", "yaw", "residual")


class MeasurementFileError(ValueError):
    """A measurement file that cannot be read; the message names the file, line and field."""


def _lines(path: Path) -> list[str]:
    """The file's lines (LF or CRLF). A last line without its line end is marked by a trailing
    None entry: the file was cut while it was written."""
    try:
        text = Path(path).read_text(encoding="utf-8", errors="replace")
    except OSError as error:
        raise MeasurementFileError(f"{path}: cannot read: {error.strerror or error}") from None
    lines = text.replace("\r\n", "\n").replace("\r", "\n").split("\n")
    if lines[-1] == "":
        return lines[:-1]
    return lines + [None]


def _number(text: str, path, line_no: int, field: str) -> float:
    text = text.strip()
    if text == "":
        return math.nan
    try:
        return float(text)
    except ValueError:
        raise MeasurementFileError(f"{path}:{line_no}: field '{field}' is {text!r}, not a number") from None


def read_qtm_tsv(path) -> pd.DataFrame:
    """Read a Qualisys Track Manager 6DOF TSV export into a tidy table.

    Returns one row per frame and body: frame, time [s], body, x, y, z [m], roll, pitch, yaw
    [rad], residual [m]. Lost frames (empty cells) are NaN. A body named in BODY_NAMES without
    columns is left out and named in ``attrs["missing_bodies"]``; a truncated last line is
    dropped and reported in ``attrs["warnings"]``. ``attrs`` also holds the header (frequency
    [Hz], bodies, description, time stamp). CRLF line ends are accepted. Anything else that
    cannot be read raises MeasurementFileError naming the file, the line and the field.
    """
    lines = _lines(path)
    cut = lines[-1] is None
    lines = [line for line in lines if line is not None]
    header: dict[str, list[str]] = {}
    line_no = 0
    while line_no < len(lines) and not lines[line_no].startswith("Frame"):
        fields = lines[line_no].split("\t")
        if fields[0].strip():
            header[fields[0].strip()] = [f.strip() for f in fields[1:]]
        line_no += 1
    missing = [key for key in QTM_REQUIRED if key not in header]
    if missing:
        raise MeasurementFileError(f"{path}: header lacks {missing} (a QTM 6D TSV export has {list(QTM_REQUIRED)})")
    if line_no == len(lines):
        raise MeasurementFileError(f"{path}: no column row starting with 'Frame'")
    if header["DATA_INCLUDED"][:1] != ["6D"]:
        raise MeasurementFileError(f"{path}:DATA_INCLUDED is {header['DATA_INCLUDED']}, expected 6D")
    frequency = _number(header["FREQUENCY"][0] if header["FREQUENCY"] else "", path, 0, "FREQUENCY")
    bodies = [b for b in header["BODY_NAMES"] if b]
    columns = lines[line_no].split("\t")
    column_line = line_no + 1
    starts = {}
    for body in bodies:
        name = f"{body} X"
        if name in columns:
            starts[body] = columns.index(name)
    missing_bodies = [b for b in bodies if b not in starts]
    if "Time" not in columns:
        raise MeasurementFileError(f"{path}:{column_line}: column row lacks 'Time'")
    time_index = columns.index("Time")
    warnings = []
    rows = []
    data = [(i + 1, line) for i, line in enumerate(lines) if i > line_no and line.strip()]
    for position, (number, line) in enumerate(data):
        fields = line.split("\t")
        last = position == len(data) - 1
        if last and cut:
            warnings.append(f"{path}:{number}: truncated last line dropped")
            continue
        if len(fields) < len(columns):
            if last:
                warnings.append(f"{path}:{number}: truncated last line dropped")
                continue
            raise MeasurementFileError(f"{path}:{number}: {len(fields)} fields, the column row has {len(columns)}")
        try:
            frame = int(_number(fields[0], path, number, "Frame"))
            time = _number(fields[time_index], path, number, "Time")
            values = {body: [_number(fields[start + i], path, number, f"{body} {QTM_FIELDS[i]}" if i == 0 else QTM_FIELDS[i])
                             for i in range(7)] for body, start in starts.items()}
        except MeasurementFileError:
            if last:
                warnings.append(f"{path}:{number}: truncated last line dropped")
                continue
            raise
        for body, (x, y, z, roll, pitch, yaw, residual) in values.items():
            rows.append((frame, time, body, x / 1000, y / 1000, z / 1000, math.radians(roll), math.radians(pitch),
                         math.radians(yaw), residual / 1000))
    table = pd.DataFrame(rows, columns=TRACK_COLUMNS)
    table.attrs.update(frequency=frequency, bodies=[b for b in bodies if b in starts], missing_bodies=missing_bodies,
                       description=" ".join(header.get("DESCRIPTION", [])), time_stamp=" ".join(header.get("TIME_STAMP", [])),
                       warnings=warnings, source=str(path))
    return table


def write_qtm_tsv(path, time, positions: dict, frequency=200.0, crlf=False, lost_frames=(), truncate_last=False,
                  extra_bodies=()) -> Path:
    """Write a synthetic QTM 6D TSV export: ``positions`` maps body name -> x along the tracker's
    axis [m] per sample of ``time`` [s]; y = 0, z = 0 and angles 0. ``lost_frames`` (indices) are
    written as empty cells; ``extra_bodies`` are named in BODY_NAMES without columns (a missing
    body); ``truncate_last`` cuts the last line in the middle of a number."""
    bodies = list(positions)
    names = bodies + list(extra_bodies)
    end = "\r\n" if crlf else "\n"
    lines = [f"NO_OF_FRAMES\t{len(time)}", "NO_OF_CAMERAS\t8", f"NO_OF_BODIES\t{len(names)}", f"FREQUENCY\t{frequency:g}",
             "NO_OF_ANALOG\t0", "ANALOG_FREQUENCY\t0", "DESCRIPTION\t--", "TIME_STAMP\t2016-06-01, 12:00:00",
             "DATA_INCLUDED\t6D", "BODY_NAMES\t" + "\t".join(names)]
    columns = ["Frame", "Time"]
    for i, body in enumerate(bodies):
        if i:
            columns.append("")
        columns += [f"{body} X"] + list(QTM_FIELDS[1:])
    lines.append("\t".join(columns))
    lost = set(lost_frames)
    for n, t in enumerate(time):
        fields = [str(n + 1), f"{t:.5f}"]
        for i, body in enumerate(bodies):
            if i:
                fields.append("")
            if n in lost:
                fields += [""] * len(QTM_FIELDS)
            else:
                fields += [f"{1000 * positions[body][n]:.4f}", "0.0000", "15.0000", "0.000", "0.000", "0.000", "0.500"]
                fields += ["1.000", "0.000", "0.000", "0.000", "1.000", "0.000", "0.000", "0.000", "1.000"]
        lines.append("\t".join(fields))
    text = end.join(lines) + end
    if truncate_last:  # the writer stopped half-way through the last line
        text = text[: len(text) - len(end) - len(lines[-1]) // 2]
    Path(path).write_text(text, encoding="utf-8", newline="")
    return Path(path)


def read_probes(path) -> pd.DataFrame:
    """Read a wave-probe ASCII file (Tecplot-like POINT zones) into a tidy table.

    Format: '#' comment lines naming the channels ("# Ch0_Incident WP   Moving   5.7187(x - zero)"),
    a TITLE="Calibration" zone of two rows (time 0: each channel's zero [V]; time 1: each
    channel's gain [mm/V]), then a TITLE="Data" zone of Time [s] and one column per channel [V].
    Returns one row per sample and channel: time [s], channel, elevation [m] = (V − zero) × gain.
    ``attrs`` holds zero [V], gain [mm/V] and the channel descriptions.
    """
    lines = _lines(path)
    if lines[-1] is None:  # a cut last line is dropped
        lines = lines[:-2]
    channels, descriptions = [], {}
    zone = None
    calibration, data = [], []
    for number, raw in enumerate(lines, start=1):
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            words = line[1:].split()
            if words:
                channels.append(words[0])
                descriptions[words[0]] = " ".join(words[1:])
            continue
        upper = line.upper()
        if upper.startswith("TITLE"):
            zone = line.split("=", 1)[1].strip().strip('"').lower() if "=" in line else None
            if zone not in ("calibration", "data"):
                raise MeasurementFileError(f"{path}:{number}: unknown zone {line!r}; expected TITLE=\"Calibration\" or TITLE=\"Data\"")
            continue
        if upper.startswith("VARIABLES") or upper.startswith("ZONE"):
            continue
        if zone is None:
            raise MeasurementFileError(f"{path}:{number}: numbers before any TITLE= zone")
        fields = line.replace(",", " ").split()
        if len(fields) != len(channels) + 1:
            if zone == "data" and number == max(i for i, l in enumerate(lines, start=1) if l.strip()):
                continue  # a truncated last line
            raise MeasurementFileError(f"{path}:{number}: {len(fields)} fields, expected Time and {len(channels)} channels")
        names = ["Time"] + channels
        values = [_number(f, path, number, names[i]) for i, f in enumerate(fields)]
        (calibration if zone == "calibration" else data).append(values)
    if not channels:
        raise MeasurementFileError(f"{path}: no '#' lines naming the channels")
    if len(calibration) != 2:
        raise MeasurementFileError(f"{path}: the Calibration zone needs 2 rows (zero, gain), found {len(calibration)}")
    zero, gain = np.array(calibration[0][1:]), np.array(calibration[1][1:])
    samples = np.array(data) if data else np.zeros((0, len(channels) + 1))
    elevation = (samples[:, 1:] - zero) * gain / 1000.0
    table = pd.DataFrame({"time": np.repeat(samples[:, 0], len(channels)),
                          "channel": np.tile(channels, len(samples)),
                          "elevation": elevation.ravel()})
    table.attrs.update(zero=dict(zip(channels, zero)), gain=dict(zip(channels, gain)), descriptions=descriptions, source=str(path))
    return table


def write_probes(path, time, elevation: dict, zero=None, gain=None, crlf=False) -> Path:
    """Write a synthetic wave-probe file: ``elevation`` maps channel -> η [m] per sample of ``time``."""
    channels = list(elevation)
    zero = zero or {c: 0.1 * (i + 1) for i, c in enumerate(channels)}
    gain = gain or {c: 20.0 + i for i, c in enumerate(channels)}
    end = "\r\n" if crlf else "\n"
    lines = [f"# {c}   Moving   {gain[c]:.4f}(x - zero)" for c in channels]
    variables = "VARIABLES=\"Time\" " + " ".join(f'"{c}"' for c in channels)
    lines += ['TITLE="Calibration"', variables, "ZONE I=2, F=POINT",
              "0 " + " ".join(f"{zero[c]:.6f}" for c in channels), "1 " + " ".join(f"{gain[c]:.6f}" for c in channels),
              'TITLE="Data"', variables, f"ZONE I={len(time)}, F=POINT"]
    for n, t in enumerate(time):
        lines.append(f"{t:.5f} " + " ".join(f"{zero[c] + 1000 * elevation[c][n] / gain[c]:.7f}" for c in channels))
    Path(path).write_text(end.join(lines) + end, encoding="utf-8", newline="")
    return Path(path)


def gap_signal(tracks: pd.DataFrame, s0: float, bodies=None, direction: int = 1, diameter: float | None = None) -> pd.DataFrame:
    """Gap s(t) = s0 + d [(x2 − x2(0)) − (x1 − x1(0))] [m] between the closest edges (Sec. II C),
    from each body's displacement along the tracker's x axis; d = +1 when that axis points with
    the waves, −1 against. bodies = (disk 1 on the wave side, disk 2); default: the first two.
    With ``diameter`` [m] and the tracker's pitch, the edges are pitched as in Eq. 9: the gap
    gains (D/2)(1 − cos θ1) + (D/2)(1 − cos θ2) (relative to t = 0), which the paper's in-plane
    definition leaves out. Returns time [s], x1, x2 [m] (displacements along the waves) and
    gap [m], lost frames dropped."""
    if direction not in (1, -1):
        raise ValueError(f"direction = {direction!r} must be +1 (tracker x with the waves) or -1")
    names = list(bodies or tracks.attrs.get("bodies") or tracks["body"].unique()[:2])
    if len(names) != 2:
        raise ValueError(f"need two bodies, got {names}")
    wide = tracks.pivot_table(index="time", columns="body", values="x", dropna=False)
    missing = [n for n in names if n not in wide.columns]
    if missing:
        raise ValueError(f"bodies {missing} are not in the tracks (bodies there: {list(wide.columns)})")
    wide = wide[names].dropna()
    x1 = direction * (wide[names[0]] - wide[names[0]].iloc[0])
    x2 = direction * (wide[names[1]] - wide[names[1]].iloc[0])
    gap = s0 + (x2 - x1).to_numpy()
    if diameter is not None:
        if "pitch" not in tracks.columns:
            raise ValueError("gap_signal: a diameter was given for pitched edges but the tracks have no pitch")
        pitch = tracks.pivot_table(index="time", columns="body", values="pitch", dropna=False).loc[wide.index, names]
        chord = 0.5 * diameter * (1 - np.cos(pitch.to_numpy()))
        gap = gap + (chord - chord[0]).sum(axis=1)
    return pd.DataFrame({"time": wide.index.to_numpy(), "x1": x1.to_numpy(), "x2": x2.to_numpy(), "gap": gap})


def detect_collisions(signal: pd.DataFrame, eps: float = 0.003, merge_radius: float = 2.0, fit_samples: int = 10,
                      case=0, method: str = "paper", apex_tolerance: float = 0.001):
    """Collisions from a ``gap_signal`` table, by the paper's method (Sec. II C) or with a
    sub-sample refinement of it.

    method="paper": a contact is a run of samples with s(t) ≤ eps (the ε band absorbs the
    in-plane edge approximation, the sampling and tracker noise; default 3 mm); the collision
    time is the sample of smallest gap in the run. The paper then confirmed events on video,
    which is not done here, so approaches closer than eps that never touch count as collisions.
    method="apex": each such run is tested for contact: lines fitted to the gap over the
    ``fit_samples`` samples before and after its smallest sample must close and open, and meet
    (the V's apex) at a gap ≤ apex_tolerance [m]; a smooth near miss has its apex near its
    minimum gap and is rejected. The collision time is the apex time (between samples).
    In both, contacts within ``merge_radius`` (2 s) of the first of a group are merged into one
    collision, the one that came closest (smallest gap, or apex gap), and each disk's velocity is the slope of a linear fit of its displacement over the
    ``fit_samples`` (10) samples before the contact; V_col = ½|V1 − V2| (Eq. 3).
    Returns (events, summary row) with the columns of ``simulate``'s events and summary.
    """
    if method not in ("paper", "apex"):
        raise ValueError(f"method = {method!r}: use 'paper' or 'apex'")
    t = signal["time"].to_numpy()
    gap = signal["gap"].to_numpy()
    x1, x2 = signal["x1"].to_numpy(), signal["x2"].to_numpy()
    below = gap <= eps
    starts = np.flatnonzero(below & ~np.concatenate([[False], below[:-1]]))
    stops = np.flatnonzero(below & ~np.concatenate([below[1:], [False]]))
    candidates = []
    for start, stop in zip(starts, stops):
        contact = start + int(np.argmin(gap[start:stop + 1]))
        before = slice(max(contact - fit_samples, 0), contact)
        if before.stop - before.start < 2:
            continue
        time = t[contact]
        if method == "apex":
            after = slice(contact + 1, min(contact + 1 + fit_samples, len(t)))
            if after.stop - after.start < 2:
                continue
            closing, offset_before = np.polyfit(t[before] - t[contact], gap[before], 1)
            opening, offset_after = np.polyfit(t[after] - t[contact], gap[after], 1)
            if not (closing < 0 < opening):
                continue
            apex = (offset_after - offset_before) / (closing - opening)
            if closing * apex + offset_before > apex_tolerance or abs(apex) > fit_samples * (t[1] - t[0]):
                continue
            time = t[contact] + apex
            depth = closing * apex + offset_before
        else:
            depth = gap[contact]
        v1 = np.polyfit(t[before], x1[before], 1)[0]
        v2 = np.polyfit(t[before], x2[before], 1)[0]
        candidates.append({"t": time, "v1": v1, "v2": v2, "depth": depth})
    # Merge: candidates within merge_radius of the first of a group are one collision, the one
    # that came closest (a near miss shortly before a contact does not take its place).
    events = []
    group: list[dict] = []
    for candidate in candidates + [None]:
        if candidate is not None and group and candidate["t"] - group[0]["t"] <= merge_radius:
            group.append(candidate)
            continue
        if group:
            chosen = min(group, key=lambda c: c["depth"])
            events.append({"case": case, "k": len(events), "t": chosen["t"], "v1": chosen["v1"], "v2": chosen["v2"],
                           "v_col": 0.5 * abs(chosen["v1"] - chosen["v2"])})
        group = [candidate] if candidate is not None else []
    table = pd.DataFrame(events, columns=["case", "k", "t", "v1", "v2", "v_col"])
    return table, collision_summary(table)


def collision_summary(events: pd.DataFrame) -> dict:
    """n_collisions, f_col [Hz], v_col_mean, v_col_max [m/s], t_first [s] and regime of one case's
    events, defined as in ``simulate``."""
    n = len(events)
    times = events["t"].to_numpy()
    return {"n_collisions": n, "f_col": float(collision_frequency(n, times[0], times[-1])) if n else 0.0,
            "v_col_mean": float(events["v_col"].mean()) if n else np.nan,
            "v_col_max": float(events["v_col"].max()) if n else np.nan,
            "t_first": float(times[0]) if n else np.nan, "regime": str(regime_of(n))}


def surge(time, x, frequency: float, start: float, stop: float) -> tuple[float, float]:
    """Surge amplitude [m] and phase [rad] (x ≈ mean + a cos(2π f t − φ)) from the FFT peak nearest
    the wave frequency (Sec. II B), over the longest whole number of wave periods in [start, stop]
    (so a pure sinusoid falls on one bin and its amplitude is exact). Samples must be evenly spaced."""
    time, x = np.asarray(time, float), np.asarray(x, float)
    keep = (time >= start) & (time <= stop) & np.isfinite(x)
    time, x = time[keep], x[keep]
    dt = float(np.median(np.diff(time)))
    samples = int(round(math.floor((time[-1] - time[0] + dt) * frequency + 1e-9) / frequency / dt))
    if samples < 4:
        raise ValueError(f"the interval [{start}, {stop}] s holds less than one wave period")
    time, x = time[:samples], x[:samples] - x[:samples].mean()
    spectrum = np.fft.rfft(x)
    bins = np.fft.rfftfreq(samples, dt)
    magnitude = np.abs(spectrum)
    peaks = [i for i in range(1, len(bins) - 1) if magnitude[i] >= magnitude[i - 1] and magnitude[i] >= magnitude[i + 1]]
    peak = min(peaks, key=lambda i: abs(bins[i] - frequency)) if peaks else int(np.argmin(abs(bins - frequency)))
    amplitude = 2 * magnitude[peak] / samples
    phase = (2 * math.pi * bins[peak] * time[0] - np.angle(spectrum[peak])) % (2 * math.pi)
    return float(amplitude), float(phase)


def surge_rao(amplitude_surge: float, wave_amplitude: float, wavenumber: float, depth: float) -> float:
    """Surge RAO a_surge tanh(kh) / a_m (Eq. 1)."""
    return amplitude_surge * math.tanh(wavenumber * depth) / wave_amplitude


def relative_surge(amplitude_1, phase_1, amplitude_2, phase_2) -> float:
    """ΔSurge = |ā (e^{iφ1} − e^{iφ2})| [m] with ā the mean of the two surge amplitudes (Eq. 4)."""
    return float(0.5 * (amplitude_1 + amplitude_2) * abs(np.exp(1j * phase_1) - np.exp(1j * phase_2)))


def drift_velocity(time, x, start: float, stop: float, phase_speed: float) -> float:
    """Mean drift velocity over [start, stop] (slope of a linear fit, removing surge over whole
    periods only approximately), normalised by the phase speed c_p = f λ (Sec. II B)."""
    time, x = np.asarray(time, float), np.asarray(x, float)
    keep = (time >= start) & (time <= stop) & np.isfinite(x)
    return float(np.polyfit(time[keep], x[keep], 1)[0] / phase_speed)


def envelope_ramp(time, t_s, beta):
    """â(t) / a_m [-] of the transient envelope: (t/t_s)^β up to t_s, 1 after (Sec. III A)."""
    time = np.asarray(time, float)
    if t_s <= 0:
        return np.ones_like(time)
    return np.where(time < t_s, np.clip(time / t_s, 0, None) ** beta, 1.0)


def envelope_model(time, amplitude, t_s, beta, phase, frequency):
    """η(0, t) = â(t) sin(−ωt + φ) with â = a_m (t/t_s)^β up to t_s, a_m after (Eq. 6, Sec. III A)."""
    time = np.asarray(time, float)
    ramp = envelope_ramp(time, t_s, beta)
    return amplitude * ramp * np.sin(-2 * math.pi * frequency * time + phase)


def fit_envelope(time, elevation, frequency: float, t_end: float | None = None, time_offset: float = 0.0) -> dict:
    """Fit â(t) sin(−ωt + φ), â = α t^β up to t_s and a_m after, to a probe record (Sec. III A).

    time [s] (shifted by ``time_offset``, e.g. the travel time from the probe to disk 1),
    elevation [m], frequency [Hz], t_end [s]: fit only up to it (default: whole record).
    For each (t_s, β) on a coarse-to-fine grid the model is linear in (a_m cos φ, a_m sin φ)
    and is solved by least squares. Returns {"amplitude", "t_s", "beta", "phase", "alpha",
    "rms"}: the first four are input columns of ``simulate``.
    """
    time = np.asarray(time, float) - time_offset
    elevation = np.asarray(elevation, float)
    keep = np.isfinite(elevation) & (time >= 0) & ((time <= t_end) if t_end is not None else True)
    time, elevation = time[keep], elevation[keep]
    omega = 2 * math.pi * frequency

    def solve(t_s, beta):
        ramp = envelope_ramp(time, t_s, beta)
        basis = np.stack([ramp * np.sin(-omega * time), ramp * np.cos(-omega * time)], axis=1)
        (c, s), *_ = np.linalg.lstsq(basis, elevation, rcond=None)
        residual = float(np.sqrt(np.mean((basis @ np.array([c, s]) - elevation) ** 2)))
        return residual, math.hypot(c, s), math.atan2(s, c) % (2 * math.pi)

    t_grid = np.linspace(0.1, max(time.max() * 0.9, 0.2), 60)
    b_grid = np.linspace(0.2, 5.0, 49)
    best = None
    for _ in range(4):
        for t_s in t_grid:
            for beta in b_grid:
                residual, amplitude, phase = solve(t_s, beta)
                if best is None or residual < best[0]:
                    best = (residual, amplitude, phase, t_s, beta)
        t_step, b_step = t_grid[1] - t_grid[0], b_grid[1] - b_grid[0]
        t_grid = np.linspace(max(best[3] - 2 * t_step, 1e-3), best[3] + 2 * t_step, 21)
        b_grid = np.linspace(max(best[4] - 2 * b_step, 1e-3), best[4] + 2 * b_step, 21)
    residual, amplitude, phase, t_s, beta = best
    return {"amplitude": amplitude, "t_s": float(t_s), "beta": float(beta), "phase": phase,
            "alpha": amplitude / t_s**beta, "rms": residual}


def simulated_tracks(result, label, noise: float = 0.0, seed: int = 0, direction: int = 1,
                     bodies=("Disk1", "Disk2")) -> pd.DataFrame:
    """A simulated case's sampled trajectories (``simulate(..., trajectories=...)``) as tracker
    tracks: the same tidy table ``read_qtm_tsv`` returns, x along the tracker axis (direction d)
    and the model's pitch (Eq. 10: the local wave slope), with optional Gaussian noise of
    ``noise`` [m] on x."""
    trajectory = result.trajectories[result.trajectories["case"] == label]
    case = result.summary.loc[label]
    t = trajectory["t"].to_numpy()
    ramp = envelope_ramp(t, case["t_s"], case["beta"])
    rng = np.random.default_rng(seed)
    frames = []
    for body, column in zip(bodies, ("X1", "X2")):
        position = trajectory[column].to_numpy()
        slope = case["amplitude"] * ramp * case["wavenumber"] * np.cos(
            case["wavenumber"] * position - 2 * np.pi * case["frequency"] * t + case["phase"])
        x = direction * position + noise * rng.standard_normal(len(trajectory))
        frames.append(pd.DataFrame({"frame": np.arange(1, len(trajectory) + 1), "time": t, "body": body, "x": x,
                                    "pitch": np.arctan(slope)}))
    tracks = pd.concat(frames, ignore_index=True)
    tracks.attrs["bodies"] = list(bodies)
    return tracks


RUNSHEET_COLUMNS = ("run", "tracks", "probes", "frequency", "amplitude", "s0")


def analyze_runs(runsheet: pd.DataFrame, base: Path = Path("."), direction: int = 1, eps: float = 0.003,
                 simulate_runs: bool = False, device: str = "cpu", bodies=None, method: str = "paper",
                 noise: float = 0.0, figure_run=None, out: Path | None = None) -> pd.DataFrame:
    """One row per run: measured run, n_collisions, f_col, v_col_mean, v_col_max, t_first, regime
    (from the tracks by ``detect_collisions``) and, with ``simulate_runs``, the same from
    ``simulate`` (the fitted envelope where a probe file is given) sampled at the tracker's rate,
    with ``noise`` [m] added, and put through the same detection, as sim_... columns; envelope
    fit columns fit_.... With ``figure_run`` and ``out``, a Fig. 4-style gap figure of that run."""
    from .engine import simulate

    missing = [c for c in ("run", "tracks", "frequency", "amplitude", "s0") if c not in runsheet.columns]
    if missing:
        raise ValueError(f"run sheet lacks column(s) {missing}; it needs {list(RUNSHEET_COLUMNS)} (probes optional)")
    rows = []
    for _, run in runsheet.iterrows():
        tracks = read_qtm_tsv(base / run["tracks"])
        signal = gap_signal(tracks, float(run["s0"]), bodies, direction)
        events, measured = detect_collisions(signal, eps=eps, case=run["run"], method=method)
        if figure_run is not None and out is not None and str(run["run"]) == str(figure_run):
            gap_figure(signal, events, Path(out) / f"gap_{run['run']}.png", eps, f"run {run['run']}: gap and detected collisions")
        row = {"run": run["run"], **measured}
        inputs = {"frequency": float(run["frequency"]), "amplitude": float(run["amplitude"]), "s0": float(run["s0"]),
                  "duration": float(signal["time"].iloc[-1])}
        probes = run.get("probes")
        if isinstance(probes, str) and probes:
            record = read_probes(base / probes)
            first = record["channel"].iloc[0]
            channel = record[record["channel"] == first]
            envelope = fit_envelope(channel["time"], channel["elevation"], inputs["frequency"])
            row.update({f"fit_{k}": v for k, v in envelope.items()})
            inputs.update({k: envelope[k] for k in ("amplitude", "t_s", "beta", "phase")})
        if simulate_runs:
            rate = tracks.attrs.get("frequency") or 200.0
            result = simulate(pd.DataFrame([inputs], index=[run["run"]]), device=device, trajectories=True, sample_rate=rate)
            simulated = gap_signal(simulated_tracks(result, run["run"], noise=noise), inputs["s0"])
            _, sim = detect_collisions(simulated, eps=eps, case=run["run"], method=method)
            row.update({f"sim_{k}": v for k, v in sim.items()})
        rows.append(row)
    return pd.DataFrame(rows)


def gap_figure(signal: pd.DataFrame, events: pd.DataFrame, path, eps: float = 0.003, title: str = ""):
    """Fig. 4 style: the gap signal with the ε band and the detected collisions."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(9, 3.5))
    ax.plot(signal["time"], 1000 * signal["gap"], lw=0.8, label="gap s(t)")
    ax.axhline(1000 * eps, color="gray", ls="--", lw=0.8, label=f"ε = {1000 * eps:g} mm")
    at = np.interp(events["t"], signal["time"], signal["gap"])
    ax.plot(events["t"], 1000 * at, "o", color="red", label="collision")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("gap [mm]")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return Path(path)
