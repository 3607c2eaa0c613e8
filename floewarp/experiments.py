"""Measurement toolkit: tracked disks and wave probes in, the tables ``simulate`` writes out.

The paper's collision detection (Sec. II C), surge, relative surge and drift (Sec. II B, E), the
fit of the transient wave envelope (Sec. III A) whose result ``simulate`` takes directly, and the
analysis of whole run sheets:

    envelope = floewarp.experiments.fit_envelope(probes_time, probes_elevation, frequency=1.0)
    result = floewarp.simulate(pd.DataFrame([{"frequency": 1.0, **envelope}]))

The file formats (Qualisys 6D TSV, wave-probe ASCII) are read and written by
``floewarp.measurement_files``; their readers and writers are re-exported here. A small example
campaign in those formats ships with the package: ``example_campaign(directory)``.

All outputs are SI: m, s, rad.
"""

from __future__ import annotations

import gzip
import math
import shutil
import warnings
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import signal as scipy_signal

from . import figures, measures
from .engine import simulate
from .measures import collision_frequency, regime_of
from .detection import DEFAULT_DETECTION, GAP_CONVENTIONS, PAPER_DETECTION, DetectionOptions
from .options import OptionRange
from .measurement_files import (MeasurementFileError, MeasurementWarning, QTM_FIELDS, QTM_LAYOUTS, TRACK_COLUMNS,
                                read_probes, read_qtm_tsv, write_probes, write_qtm_tsv)

__all__ = ["DEFAULT_DETECTION", "DetectionOptions", "EVENT_COLUMNS", "EnvelopeFit", "GAP_CONVENTIONS", "GapConventionError",
           "MeasurementFileError", "PAPER_DETECTION", "MeasurementWarning", "QTM_FIELDS", "QTM_LAYOUTS", "RUNSHEET_COLUMNS",
           "TRACK_COLUMNS", "analyze_runs", "collision_summary", "detect_collisions", "drift_velocity", "envelope_model",
           "envelope_ramp", "example_campaign", "fit_envelope", "gap_convention", "gap_signal", "jolts", "read_probes", "read_qtm_tsv",
           "relative_surge", "rest_distance", "simulated_tracks", "surge", "surge_rao", "write_probes", "write_qtm_tsv"]


class EnvelopeFit(dict):
    """The transient envelope fitted to a probe record (``fit_envelope``).

    As a dict it holds exactly the input columns of ``simulate`` it determines: amplitude a_m [m],
    t_s [s], beta [-] and phase φ₀ [rad], so ``{"frequency": f, **fit}`` is a cases row. The
    fit's alpha = a_m / t_s^β [m / s^β] and rms (the residual [m]) are attributes."""

    def __init__(self, amplitude: float, t_s: float, beta: float, phase: float, rms: float):
        super().__init__(amplitude=amplitude, t_s=t_s, beta=beta, phase=phase)
        self.rms = rms

    @property
    def alpha(self) -> float:
        return self["amplitude"] / self["t_s"] ** self["beta"] if self["t_s"] > 0 else self["amplitude"]

    def diagnostics(self) -> dict:
        """The four inputs with alpha and rms, e.g. for a table of fits."""
        return {**self, "alpha": self.alpha, "rms": self.rms}


class GapConventionError(ValueError):
    """A run whose rest distance fits neither gap convention: refused rather than analysed."""


#: The lab disks' diameter [m] (Sec. II A), the default of the tracker gap.
LAB_DIAMETER = 0.4


def _body_columns(tracks: pd.DataFrame, names, value: str, lost_frames: str) -> tuple[pd.DataFrame, int]:
    """One column per body of ``value`` on the tracker's time stamps, lost frames bridged by linear
    interpolation in time or their rows dropped (``DetectionOptions.lost_frames``), and how many
    samples were filled in."""
    wide = tracks.pivot_table(index="time", columns="body", values=value, dropna=False)[names]
    lost = wide.isna()
    if lost_frames == "bridge":
        # Only inside each body's record: nothing is made up before its first or after its last frame.
        wide = wide.interpolate(method="index", limit_area="inside")
    wide = wide.dropna()
    return wide, int(lost.loc[wide.index].to_numpy().sum())


def rest_distance(time, x1, x2, window: float) -> float:
    """The rest distance [m]: median |x2 − x1| of two tracker positions [m] over the first ``window``
    seconds of the record (still water before the waves arrive). time [s], x1, x2: one shape."""
    time, x1, x2 = (np.asarray(v, float) for v in (time, x1, x2))
    return float(np.median(np.abs(x2 - x1)[time <= time[0] + window]))


def gap_convention(distance: float, s0: float, diameter: float = LAB_DIAMETER,
                   options: DetectionOptions = DEFAULT_DETECTION) -> str:
    """Which gap convention (``GAP_CONVENTIONS``) a tracked run with this ``rest_distance`` r [m]
    follows: "centres" where |r − (D + s0)| ≤ centres_tolerance, "body_local" where r ≤
    local_tolerance; s0, D [m]. A rest distance that fits neither raises ``GapConventionError``
    naming both distances and the override."""
    centres = abs(distance - (diameter + s0))
    if centres <= options.centres_tolerance:
        return "centres"
    if distance <= options.local_tolerance:
        return "body_local"
    raise GapConventionError(
        f"the bodies rest {1000 * distance:.1f} mm apart along the tracker's x (median over the first "
        f"{options.rest_window:g} s), {1000 * centres:.1f} mm from D + s0 = {1000 * (diameter + s0):.1f} mm (absolute "
        f"centres need {1000 * options.centres_tolerance:g} mm or less) and {1000 * distance:.1f} mm from 0 (body-local "
        f"needs {1000 * options.local_tolerance:g} mm or less): neither convention fits. Check the bodies, s0 and the "
        "diameter, or choose the convention with --gap-from centres, body_local or first_frame "
        "(DetectionOptions.gap_from)")


def gap_signal(tracks: pd.DataFrame, s0: float | None = None, bodies=None, direction: int = 1,
               diameter: float = LAB_DIAMETER, options: DetectionOptions = DEFAULT_DETECTION) -> pd.DataFrame:
    """Gap s(t) [m] between the closest edges of the two disks from a tracked run
    (``read_qtm_tsv``), formed as ``options`` says (``DetectionOptions``: gap_from, lost_frames,
    pitched_edges): by default in the convention the file follows, decided from its rest distance
    (``gap_convention``): |x2 − x1| − D for absolute centres (Eq. 2), s0 + d (x2 − x1) for
    body-local positions, d = +1 when the tracker's x axis points with the waves and −1 against.
    bodies = (disk 1 on the wave side, disk 2); default: the first two. s0 [m]: the run sheet's
    initial gap (needed by every convention but "centres"). diameter D [m] (the lab disks' 0.4 m
    by default).

    Returns time [s], x1, x2 [m] (each disk's displacement along the waves since the first frame)
    and gap [m]; attrs: gap_convention (the convention used), rest_distance (median |x2 − x1| over
    the rest window [m]), frames_bridged (samples filled in), initial_gap (the gap at the first
    frame [m], which a run sheet's s0 should match)."""
    if direction not in (1, -1):
        raise ValueError(f"direction = {direction!r} must be +1 (tracker x with the waves) or -1")
    if options.gap_from != "centres" and s0 is None:
        raise ValueError(f"gap_signal: gap_from = {options.gap_from!r} needs the initial gap s0 [m]")
    if not (isinstance(diameter, (int, float, np.floating)) and math.isfinite(diameter) and diameter > 0):
        raise ValueError(f"diameter = {diameter!r} must be a positive number [m]")
    names = list(bodies or tracks.attrs.get("bodies") or tracks["body"].unique()[:2])
    if len(names) != 2:
        raise ValueError(f"need two bodies, got {names}")
    missing = [n for n in names if n not in set(tracks["body"])]
    if missing:
        raise ValueError(f"bodies {missing} are not in the tracks (bodies there: {sorted(set(tracks['body']))})")
    wide, bridged = _body_columns(tracks, names, "x", options.lost_frames)
    if wide.empty:
        raise ValueError(f"bodies {names} are never tracked in the same frame")
    position_1, position_2 = wide[names[0]].to_numpy(), wide[names[1]].to_numpy()
    time = wide.index.to_numpy()
    rest = rest_distance(time, position_1, position_2, options.rest_window)
    convention = gap_convention(rest, s0, diameter, options) if options.gap_from == "auto" else options.gap_from
    x1 = direction * (position_1 - position_1[0])
    x2 = direction * (position_2 - position_2[0])
    if convention == "centres":
        gap = np.abs(position_2 - position_1) - diameter
    elif convention == "body_local":
        gap = s0 + direction * (position_2 - position_1)
    else:
        gap = s0 + (x2 - x1)
    if options.pitched_edges:
        if "pitch" not in tracks.columns:
            raise ValueError("gap_signal: pitched edges need the tracker's pitch, which the tracks do not have")
        pitch = _body_columns(tracks, names, "pitch", options.lost_frames)[0].reindex(wide.index)
        chord = 0.5 * diameter * (1 - np.cos(pitch.to_numpy()))
        gap = gap + (chord - chord[0]).sum(axis=1)
    signal = pd.DataFrame({"time": time, "x1": x1, "x2": x2, "gap": gap})
    signal.attrs.update(gap_convention=convention, rest_distance=rest, frames_bridged=bridged,
                        initial_gap=float(gap[0]))
    return signal


def _velocity(t, x, window: slice) -> float:
    """Slope [m/s] of a linear fit of x [m] over t [s] in ``window``; NaN with fewer than 2 samples."""
    return float(np.polyfit(t[window], x[window], 1)[0]) if window.stop - window.start >= 2 else math.nan


def _band_candidates(t, gap, options: DetectionOptions) -> list[dict]:
    """Sec. II C's contacts ("paper", "apex"): each run of samples with gap ≤ eps, at its closest
    sample (or its V's apex), with the velocities fitted before and after it."""
    fit_samples, below = options.fit_samples, gap <= options.eps
    starts = np.flatnonzero(below & ~np.concatenate([[False], below[:-1]]))
    stops = np.flatnonzero(below & ~np.concatenate([below[1:], [False]]))
    candidates = []
    for start, stop in zip(starts, stops):
        contact = start + int(np.argmin(gap[start:stop + 1]))
        before = slice(max(contact - fit_samples, 0), contact)
        after = slice(contact + 1, min(contact + 1 + fit_samples, len(t)))
        if before.stop - before.start < 2:
            continue
        time, depth = t[contact], gap[contact]
        if options.method == "apex":
            if after.stop - after.start < 2:
                continue
            closing, offset_before = np.polyfit(t[before] - t[contact], gap[before], 1)
            opening, offset_after = np.polyfit(t[after] - t[contact], gap[after], 1)
            if not (closing < 0 < opening):
                continue
            apex = (offset_after - offset_before) / (closing - opening)
            if closing * apex + offset_before > options.apex_tolerance or abs(apex) > fit_samples * (t[1] - t[0]):
                continue
            time = t[contact] + apex
            depth = closing * apex + offset_before
        candidates.append({"t": time, "depth": depth, "before": before, "after": after})
    return candidates


def _merged(candidates: list[dict], merge_radius: float) -> list[dict]:
    """Candidates within merge_radius of the first of a group are one collision, the one that came
    closest (a near miss shortly before a contact does not take its place): Sec. II C."""
    events, group = [], []
    for candidate in candidates + [None]:
        if candidate is not None and group and candidate["t"] - group[0]["t"] <= merge_radius:
            group.append(candidate)
            continue
        if group:
            events.append(min(group, key=lambda c: c["depth"]))
        group = [candidate] if candidate is not None else []
    return events


def jolts(time, x, frequency: float, options: DetectionOptions = DEFAULT_DETECTION) -> np.ndarray:
    """A track's high-passed position [m], shape of ``x``: a causal Butterworth high-pass of order
    ``options.highpass_order`` with its cutoff at ``options.highpass_cutoff`` × the wave frequency
    [Hz], run forward from the record's first sample (the track is taken relative to it, so the
    filter starts at rest). The waves' surge falls below its cutoff; a collision's sudden change of
    velocity does not. time [s] (evenly spaced), x [m]."""
    time, x = np.asarray(time, float), np.asarray(x, float)
    rate = 1.0 / float(np.median(np.diff(time)))
    cutoff = options.highpass_cutoff * frequency
    if not 0 < cutoff < rate / 2:
        raise ValueError(f"the high-pass cutoff {options.highpass_cutoff:g} × {frequency:g} Hz = {cutoff:g} Hz must lie "
                         f"below the tracker's Nyquist frequency {rate / 2:g} Hz (option 'highpass_cutoff')")
    b, a = scipy_signal.butter(options.highpass_order, cutoff, btype="highpass", fs=rate)
    return scipy_signal.lfilter(b, a, x - x[0])


def _authors_candidates(t, gap, x1, x2, frequency: float, options: DetectionOptions) -> list[dict]:
    """The authors' collisions: contact samples (gap ≤ contact_gap, or ≤ near_gap where both tracks
    jolt by ≥ jolt), grouped wherever consecutive ones are more than merge_radius apart, each group
    at its sample of smallest gap, with fits over the fit_samples samples ending and starting there."""
    if frequency is None or not (math.isfinite(frequency) and frequency > 0):
        raise ValueError(f"method 'authors' needs the wave frequency [Hz] for its high-pass, got {frequency!r}")
    near = (gap > options.contact_gap) & (gap <= options.near_gap)
    both_jolt = (np.abs(jolts(t, x1, frequency, options)) >= options.jolt) & \
        (np.abs(jolts(t, x2, frequency, options)) >= options.jolt)
    samples = np.flatnonzero((gap <= options.contact_gap) | (near & both_jolt))
    if not len(samples):
        return []
    groups = np.split(samples, np.flatnonzero(np.diff(t[samples]) > options.merge_radius) + 1)
    events = []
    for group in groups:
        contact = int(group[np.argmin(gap[group])])
        events.append({"t": t[contact], "depth": gap[contact],
                       "before": slice(max(contact - options.fit_samples + 1, 0), contact + 1),
                       "after": slice(contact, min(contact + options.fit_samples, len(t)))})
    return events


EVENT_COLUMNS = ["case", "k", "t", "v1", "v2", "v_col", "v_col_after", "restitution", "gap_min"]


def detect_collisions(signal: pd.DataFrame, eps: float | None = None, merge_radius: float | None = None,
                      fit_samples: int | None = None, case=0, method: str | None = None,
                      apex_tolerance: float | None = None, frequency: float | None = None,
                      options: DetectionOptions = DEFAULT_DETECTION):
    """Collisions from a ``gap_signal`` table by ``options.method`` (``DetectionOptions``: the
    authors' detection by default, Sec. II C as written with "paper", its sub-sample refinement with
    "apex"); the keywords, where given, change ``options``. frequency [Hz]: the wave frequency, which
    the authors' high-pass needs.

    Returns (events, summary row): events has one row per collision with case, k, t [s] (the
    contact sample, or the apex time), v1, v2 [m/s] (each disk's velocity going into the contact),
    v_col = ½|V1 − V2| [m/s] (Eq. 3), v_col_after (the same from the fits after it), restitution
    (v_col_after / v_col) and gap_min [m] (the gap there); the summary has the columns of
    ``simulate``'s summary (``collision_summary``).
    """
    changes = {name: value for name, value in (("eps", eps), ("merge_radius", merge_radius), ("fit_samples", fit_samples),
                                               ("method", method), ("apex_tolerance", apex_tolerance)) if value is not None}
    options = options.replace(**changes)
    t = signal["time"].to_numpy()
    gap = signal["gap"].to_numpy()
    x1, x2 = signal["x1"].to_numpy(), signal["x2"].to_numpy()
    if options.method == "authors":
        chosen = _authors_candidates(t, gap, x1, x2, frequency, options)
    else:
        chosen = _merged(_band_candidates(t, gap, options), options.merge_radius)
    events = []
    for k, event in enumerate(chosen):
        v1, v2 = _velocity(t, x1, event["before"]), _velocity(t, x2, event["before"])
        after = 0.5 * abs(_velocity(t, x1, event["after"]) - _velocity(t, x2, event["after"]))
        v_col = 0.5 * abs(v1 - v2)
        events.append({"case": case, "k": k, "t": event["t"], "v1": v1, "v2": v2, "v_col": v_col, "v_col_after": after,
                       "restitution": after / v_col if v_col > 0 else math.nan, "gap_min": event["depth"]})
    table = pd.DataFrame(events, columns=EVENT_COLUMNS)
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
    """Surge RAO a_surge tanh(kh) / a_m (Eq. 1) of a measured surge amplitude [m] (``surge``);
    the simulations' summary uses the same definition (``floewarp.measures.surge_rao``)."""
    return float(measures.surge_rao(amplitude_surge, wave_amplitude, wavenumber, depth))


def relative_surge(amplitude_1, phase_1, amplitude_2, phase_2) -> float:
    """ΔSurge = |ā (e^{iφ1} − e^{iφ2})| [m] with ā the mean of the two surge amplitudes (Eq. 4), as
    the simulations' summary defines it (``floewarp.measures.relative_surge``)."""
    return float(measures.relative_surge(amplitude_1, phase_1, amplitude_2, phase_2))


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
    and is solved by least squares (its 2 × 2 normal equations, for every β of a t_s at once). Returns an ``EnvelopeFit``: a dict of the input columns
    amplitude [m], t_s [s], beta and phase [rad] that ``simulate`` takes as they are, with the
    fit's alpha = a_m / t_s^β and its rms residual [m] as attributes.
    """
    time = np.asarray(time, float) - time_offset
    elevation = np.asarray(elevation, float)
    keep = np.isfinite(elevation) & (time >= 0) & ((time <= t_end) if t_end is not None else True)
    time, elevation = time[keep], elevation[keep]
    omega = 2 * math.pi * frequency
    sine, cosine = np.sin(-omega * time), np.cos(-omega * time)
    energy = float(elevation @ elevation)

    def solve(t_s, betas):
        """The least-squares fit at t_s for every β of ``betas``: its normal equations are 2 × 2 in
        (a_m cos φ, a_m sin φ), built from the ramps of all β at once. Returns the rms residuals
        [m], amplitudes [m] and phases [rad], each of shape (betas,)."""
        ramp = np.where(time < t_s, np.clip(time / t_s, 0, None)[None, :] ** betas[:, None], 1.0) if t_s > 0 \
            else np.ones((len(betas), len(time)))
        rs, rc = ramp * sine, ramp * cosine
        ss, sc, cc = np.einsum("bt,bt->b", rs, rs), np.einsum("bt,bt->b", rs, rc), np.einsum("bt,bt->b", rc, rc)
        bs, bc = rs @ elevation, rc @ elevation
        determinant = ss * cc - sc * sc
        c = (cc * bs - sc * bc) / determinant
        s_ = (ss * bc - sc * bs) / determinant
        # ‖η − Φx‖² = ηᵀη − bᵀx at the least-squares solution x.
        residual = np.sqrt(np.maximum(energy - (c * bs + s_ * bc), 0.0) / len(time))
        return residual, np.hypot(c, s_), np.mod(np.arctan2(s_, c), 2 * math.pi)

    t_grid = np.linspace(0.1, max(time.max() * 0.9, 0.2), 60)
    b_grid = np.linspace(0.2, 5.0, 49)
    best = None
    for _ in range(4):
        for t_s in t_grid:
            residuals, amplitudes, phases = solve(t_s, b_grid)
            k = int(np.argmin(residuals))
            if best is None or residuals[k] < best[0]:
                best = (float(residuals[k]), float(amplitudes[k]), float(phases[k]), t_s, b_grid[k])
        t_step, b_step = t_grid[1] - t_grid[0], b_grid[1] - b_grid[0]
        t_grid = np.linspace(max(best[3] - 2 * t_step, 1e-3), best[3] + 2 * t_step, 21)
        b_grid = np.linspace(max(best[4] - 2 * b_step, 1e-3), best[4] + 2 * b_step, 21)
    residual, amplitude, phase, t_s, beta = best
    return EnvelopeFit(amplitude=amplitude, t_s=float(t_s), beta=float(beta), phase=phase, rms=residual)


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


RUNSHEET_COLUMNS = ("run", "tracks", "probes", "frequency", "amplitude", "s0", "diameter")
#: Allowed noise [m] of the simulated tracks of ``analyze_runs``.
NOISE_RANGE = OptionRange(0.0, 0.1, "m", low_open=False)
#: A tracker gap at the first frame this far [m] from the run sheet's s0 is reported: a wrong body
#: order, direction or diameter, or a record that starts mid-surge.
INITIAL_GAP_WARNING = 0.005


def check_analysis_options(direction=1, noise=0.0) -> None:
    """ValueError naming the option for a direction other than ±1 or a noise outside NOISE_RANGE
    (the detection's own options are checked by ``DetectionOptions``)."""
    if direction not in (1, -1):
        raise ValueError(f"option 'direction' = {direction!r}: use +1 (tracker x with the waves) or -1")
    NOISE_RANGE.check("noise", noise)


def check_runsheet(runsheet: pd.DataFrame, base: Path = Path(".")) -> pd.DataFrame:
    """The run sheet with its checks done: required columns, unique run labels, numbers in range
    (frequency > 0 Hz, amplitude ≥ 0 m, s0 > 0 m, diameter > 0 m where given, else the lab disks'
    0.4 m) and files that exist; ValueError or MeasurementFileError naming the column, the runs
    and the files otherwise."""
    missing = [c for c in ("run", "tracks", "frequency", "amplitude", "s0") if c not in runsheet.columns]
    if missing:
        raise ValueError(f"run sheet lacks column(s) {missing}; it needs {list(RUNSHEET_COLUMNS)} (probes optional)")
    if len(runsheet) == 0:
        raise ValueError("the run sheet has no runs")
    sheet = runsheet.copy()
    sheet["run"] = sheet["run"].astype(str)
    duplicated = sheet["run"][sheet["run"].duplicated()].tolist()
    if duplicated:
        raise ValueError(f"run sheet: run label(s) {duplicated} appear more than once")
    if "diameter" not in sheet:
        sheet["diameter"] = LAB_DIAMETER
    for name, low, low_open, unit in (("frequency", 0.0, True, "Hz"), ("amplitude", 0.0, False, "m"), ("s0", 0.0, True, "m"),
                                      ("diameter", 0.0, True, "m")):
        values = pd.to_numeric(sheet[name], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(values) | ((values <= low) if low_open else (values < low))
        if bad.any():
            runs = sheet["run"][bad].tolist()
            raise ValueError(f"run sheet column '{name}' is not a number or out of range for run(s) {runs} "
                             f"(values {sheet[name][bad].tolist()[:5]}); allowed {'(' if low_open else '['}{low:g}, inf) {unit}")
        sheet[name] = values
    for column in ("tracks", "probes"):
        if column not in sheet:
            continue
        for run, name in zip(sheet["run"], sheet[column]):
            if column == "probes" and not (isinstance(name, str) and name):
                continue
            if not (Path(base) / str(name)).is_file():
                raise MeasurementFileError(f"run {run}: {column} file {Path(base) / str(name)} does not exist")
    return sheet


def analyze_runs(runsheet: pd.DataFrame, base: Path = Path("."), direction: int = 1, eps: float | None = None,
                 simulate_runs: bool = False, device: str = "cpu", bodies=None, method: str | None = None,
                 noise: float = 0.0, figure_run=None, out: Path | None = None, allow_partial: bool = False,
                 log=None, options: DetectionOptions = DEFAULT_DETECTION) -> pd.DataFrame:
    """One row per run: measured run, n_collisions, f_col, v_col_mean, v_col_max, t_first, regime
    (from the tracks by ``gap_signal`` and ``detect_collisions`` with ``options``: by default the
    gap convention decided per run and the authors' detection; ``eps`` and ``method``, where given,
    change it), restitution_mean (mean of the collisions' restitution), gap_convention (the
    convention the gap was formed in), rest_distance (the bodies' distance at rest [m]),
    record_fraction (frames read / announced), frames_bridged (lost samples filled in),
    initial_gap (the gap at the first frame [m]) and, with ``simulate_runs``, the same from ``simulate`` (the fitted
    envelope where a probe file is given) sampled at the tracker's rate, with ``noise`` [m] added,
    and put through the same detection, as sim_... columns; envelope fit columns fit_.... With
    ``figure_run`` and ``out``, a Fig. 4-style gap figure of that run. A run whose tracker gap at
    the first frame is more than INITIAL_GAP_WARNING from its s0 is named to ``log``. A run whose rest
    distance fits neither gap convention (``gap_convention``) is refused with a
    ``GapConventionError`` naming the run; nothing is returned for any run.

    Everything is checked before any file is analysed: the options, the run sheet, that its files
    exist and that ``figure_run`` is one of its runs. A tracker file that holds less than the
    frames its header announces is refused (MeasurementFileError stating how much it holds)
    unless ``allow_partial``. ``log`` receives one line per run (file layout, frames)."""
    check_analysis_options(direction, noise)
    options = options.replace(**{name: value for name, value in (("eps", eps), ("method", method)) if value is not None})
    sheet = check_runsheet(runsheet, base)
    if figure_run is not None and str(figure_run) not in set(sheet["run"]):
        raise ValueError(f"option 'figure' = {figure_run!r} is not a run of the run sheet; its runs are {list(sheet['run'])}")
    rows = []
    for _, run in sheet.iterrows():
        path = Path(base) / run["tracks"]
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", MeasurementWarning)  # reported below, once, with the run's name
            tracks = read_qtm_tsv(path)
        fraction = tracks.attrs["record_fraction"]
        if fraction < 1.0 and not allow_partial:
            raise MeasurementFileError(
                f"run {run['run']}: {path} holds {tracks.attrs['frames_read']} of the {tracks.attrs['frames_announced']} "
                f"frames its header announces ({100 * fraction:.2f} % of the record); a cut record gives too few "
                "collisions. Re-export it, or pass allow_partial=True (--allow-partial) to analyse what it holds")
        if log is not None:
            log(f"run {run['run']}: {path.name}: {tracks.attrs['layout_description']}, bodies {tracks.attrs['bodies']}, "
                f"{tracks.attrs['frames_read']}/{tracks.attrs['frames_announced']} frames at {tracks.attrs['frequency']:g} Hz"
                + "".join(f"; warning: {w}" for w in tracks.attrs["warnings"]))
        try:
            signal = gap_signal(tracks, float(run["s0"]), bodies, direction, float(run["diameter"]), options)
        except GapConventionError as error:
            raise GapConventionError(f"run {run['run']}: {path}: {error}") from None
        if log is not None:
            log(f"run {run['run']}: gap from {GAP_CONVENTIONS[signal.attrs['gap_convention']]} (bodies "
                f"{1000 * signal.attrs['rest_distance']:.1f} mm apart at rest)")
        events, measured = detect_collisions(signal, case=run["run"], frequency=float(run["frequency"]), options=options)
        if log is not None and abs(signal.attrs["initial_gap"] - run["s0"]) > INITIAL_GAP_WARNING:
            log(f"run {run['run']}: the tracker puts the disks {1000 * signal.attrs['initial_gap']:.1f} mm apart at the "
                f"first frame, the run sheet says s0 = {1000 * run['s0']:.1f} mm: check the bodies' order, --direction "
                "and the diameter, or whether the record starts mid-surge")
        if figure_run is not None and out is not None and str(run["run"]) == str(figure_run):
            figures.gap_figure(signal, events, Path(out) / f"gap_{run['run']}.png", options.eps,
                               f"run {run['run']}: gap and detected collisions")
        row = {"run": run["run"], **measured, "restitution_mean": float(events["restitution"].mean()) if len(events) else np.nan,
               "gap_convention": signal.attrs["gap_convention"], "rest_distance": signal.attrs["rest_distance"],
               "record_fraction": fraction, "frames_bridged": signal.attrs["frames_bridged"],
               "initial_gap": signal.attrs["initial_gap"]}
        inputs = {"frequency": float(run["frequency"]), "amplitude": float(run["amplitude"]), "s0": float(run["s0"]),
                  "diameter": float(run["diameter"]), "duration": float(signal["time"].iloc[-1])}
        probes = run.get("probes")
        if isinstance(probes, str) and probes:
            record = read_probes(Path(base) / probes)
            first = record.attrs["channels"][0]
            channel = record[record["channel"] == first]
            envelope = fit_envelope(channel["time"], channel["elevation"], inputs["frequency"])
            row.update({f"fit_{k}": v for k, v in envelope.diagnostics().items()})
            inputs.update(envelope)
        if simulate_runs:
            rate = tracks.attrs.get("frequency") or 200.0
            result = simulate(pd.DataFrame([inputs], index=[run["run"]]), device=device, trajectories=True, sample_rate=rate)
            simulated = gap_signal(simulated_tracks(result, run["run"], noise=noise), inputs["s0"],
                                   diameter=inputs["diameter"], options=options)
            _, sim = detect_collisions(simulated, case=run["run"], frequency=inputs["frequency"], options=options)
            row.update({f"sim_{k}": v for k, v in sim.items()})
        rows.append(row)
    return pd.DataFrame(rows)


EXAMPLE_CAMPAIGN = "example_campaign"


def example_campaign(directory) -> Path:
    """Write the example basin campaign that ships with floewarp into ``directory``; returns the
    path of its run sheet, ready for ``analyze_runs`` or ``floewarp analyze``.

    Three runs of the paper's set-up (D = 0.4 m, s0 = 20 mm), simulated with floewarp and
    written in the real export formats with tracker and probe noise: per run a Qualisys 6D TSV
    of the two bodies "Ice 2 V2" (wave side) and "Ice 3" (200 Hz, 60 s, CRLF, one empty field
    between bodies) and a four-channel wave-probe file; and ``runsheet.csv``. Made by
    ``studies/make_example_campaign.py``, whose run table is in the sheet's ``note`` column."""
    directory = Path(directory)
    directory.mkdir(parents=True, exist_ok=True)
    source = resources.files("floewarp").joinpath("data", EXAMPLE_CAMPAIGN)
    for entry in source.iterdir():
        if entry.name.endswith(".gz"):
            (directory / entry.name[:-3]).write_bytes(gzip.decompress(entry.read_bytes()))
        elif entry.is_file():
            with entry.open("rb") as handle, open(directory / entry.name, "wb") as target:
                shutil.copyfileobj(handle, target)
    return directory / "runsheet.csv"
