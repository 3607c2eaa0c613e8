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

import dataclasses
import gzip
import math
import shutil
import warnings
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np
import pandas as pd

from . import figures, measures
from .engine import simulate
from .measures import collision_frequency, regime_of
from .options import OptionRange
from .paper import MERGE_RADIUS
from .measurement_files import (MeasurementFileError, MeasurementWarning, QTM_FIELDS, QTM_LAYOUTS, TRACK_COLUMNS,
                                read_probes, read_qtm_tsv, write_probes, write_qtm_tsv)

__all__ = ["DetectionOptions", "EnvelopeFit", "MeasurementFileError", "PAPER_DETECTION", "MeasurementWarning", "QTM_FIELDS", "QTM_LAYOUTS", "RUNSHEET_COLUMNS",
           "TRACK_COLUMNS", "analyze_runs", "collision_summary", "detect_collisions", "drift_velocity", "envelope_model",
           "envelope_ramp", "example_campaign", "fit_envelope", "gap_signal", "read_probes", "read_qtm_tsv",
           "relative_surge", "simulated_tracks", "surge", "surge_rao", "write_probes", "write_qtm_tsv"]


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


@dataclass(frozen=True)
class DetectionOptions:
    """The choices by which collisions are found in tracked runs (Sec. II C). Every default is the
    paper's; each alternative is what another reading of the records would do, kept so that its
    effect can be measured.

    gap_from: how the gap s(t) between the closest edges is formed. "tracker" (the paper's Eq. 2):
    from the tracker's positions of the disk centres, s = d (X2 − X1) − D, so the record may start
    anywhere. "first_frame": s0 + d [(X2 − X2(0)) − (X1 − X1(0))], which assumes the disks rest s0
    apart at the first frame; a record that starts mid-surge, or a first frame's tracker noise,
    offsets the whole gap by that frame's error.
    lost_frames: frames the tracker lost (NaN in the export). "bridge": each body's lost frames are
    filled by linear interpolation in time between its frames either side (what the tracker's
    gap-fill does before an export), so the record keeps one sample every 1/200 s, the contact
    band can still be reached when the tracker loses a disk at a contact, and the velocity fits
    span the 10 time steps Sec. II C names. "drop": rows where either body is lost are left out
    (a contact inside a burst of lost frames can then be missed, and a fit spans more time).
    Frames lost before a body's first or after its last tracked frame are dropped either way.
    pitched_edges: False (the paper's in-plane edges, X ± D/2); True adds the edges' pitch from
    the tracker's pitch, (D/2)(1 − cos θ) per disk (Eq. 9), relative to the first frame.
    eps [m]: the contact band: a contact is a run of samples with s(t) ≤ eps (the paper's 3 mm,
    which absorbs the in-plane approximation, small errors of the initial separation and tracker
    noise). merge_radius [s]: contacts within this time of the first of a group are one collision
    (the paper's 2 s radius), the one that came closest. fit_samples: samples of the linear fit of
    each disk's displacement that gives its velocity going into a contact (the paper's 10).
    method: "paper" (the band alone; the paper then confirmed its events on video) or "apex" (an
    automatic stand-in for the video check: lines fitted before and after the closest sample must
    close and open and meet at a gap ≤ apex_tolerance [m]).
    """

    gap_from: str = "tracker"
    lost_frames: str = "bridge"
    pitched_edges: bool = False
    eps: float = 0.003
    merge_radius: float = MERGE_RADIUS
    fit_samples: int = 10
    method: str = "paper"
    apex_tolerance: float = 0.001

    CHOICES = {"gap_from": ("tracker", "first_frame"), "lost_frames": ("bridge", "drop"), "method": ("paper", "apex")}
    RANGES = {"eps": OptionRange(0.0, 0.1, "m", low_open=False), "merge_radius": OptionRange(0.0, 60.0, "s", low_open=False),
              "apex_tolerance": OptionRange(0.0, 0.1, "m", low_open=False),
              "fit_samples": OptionRange(2, 1000, "samples", integer=True)}

    def __post_init__(self):
        for name, allowed in self.CHOICES.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f"option '{name}' = {getattr(self, name)!r}: use one of {list(allowed)}")
        for name, allowed in self.RANGES.items():
            allowed.check(name, getattr(self, name))
        if not isinstance(self.pitched_edges, (bool, np.bool_)):
            raise ValueError(f"option 'pitched_edges' = {self.pitched_edges!r} must be True or False")

    def replace(self, **changes) -> DetectionOptions:
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise ValueError(f"unknown detection option(s) {unknown}; allowed: {[f.name for f in dataclasses.fields(self)]}")
        return dataclasses.replace(self, **changes)


#: The paper's detection (Sec. II C).
PAPER_DETECTION = DetectionOptions()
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


def gap_signal(tracks: pd.DataFrame, s0: float | None = None, bodies=None, direction: int = 1,
               diameter: float = LAB_DIAMETER, options: DetectionOptions = PAPER_DETECTION) -> pd.DataFrame:
    """Gap s(t) [m] between the closest edges of the two disks (Sec. II C, Eq. 2) from a tracked run
    (``read_qtm_tsv``), formed as ``options`` says (``DetectionOptions``: gap_from, lost_frames,
    pitched_edges; the paper's by default): s = d (X2 − X1) − D from the tracker's positions, d = +1
    when the tracker's x axis points with the waves and −1 against. bodies = (disk 1 on the wave
    side, disk 2); default: the first two. s0 [m]: the run sheet's initial gap, needed for
    gap_from = "first_frame". diameter D [m] (the lab disks' 0.4 m by default).

    Returns time [s], x1, x2 [m] (each disk's displacement along the waves since the first frame)
    and gap [m]; attrs: frames_bridged (samples filled in), initial_gap (the gap at the first frame
    [m], which a run sheet's s0 should match)."""
    if direction not in (1, -1):
        raise ValueError(f"direction = {direction!r} must be +1 (tracker x with the waves) or -1")
    if options.gap_from == "first_frame" and s0 is None:
        raise ValueError("gap_signal: gap_from = 'first_frame' needs the initial gap s0 [m]")
    if not (isinstance(diameter, (int, float, np.floating)) and math.isfinite(diameter) and diameter > 0):
        raise ValueError(f"diameter = {diameter!r} must be a positive number [m]")
    names = list(bodies or tracks.attrs.get("bodies") or tracks["body"].unique()[:2])
    if len(names) != 2:
        raise ValueError(f"need two bodies, got {names}")
    missing = [n for n in names if n not in set(tracks["body"])]
    if missing:
        raise ValueError(f"bodies {missing} are not in the tracks (bodies there: {sorted(set(tracks['body']))})")
    wide, bridged = _body_columns(tracks, names, "x", options.lost_frames)
    x1 = direction * (wide[names[0]] - wide[names[0]].iloc[0])
    x2 = direction * (wide[names[1]] - wide[names[1]].iloc[0])
    if options.gap_from == "tracker":
        gap = (direction * (wide[names[1]] - wide[names[0]]) - diameter).to_numpy()
    else:
        gap = s0 + (x2 - x1).to_numpy()
    if options.pitched_edges:
        if "pitch" not in tracks.columns:
            raise ValueError("gap_signal: pitched edges need the tracker's pitch, which the tracks do not have")
        pitch = _body_columns(tracks, names, "pitch", options.lost_frames)[0].reindex(wide.index)
        chord = 0.5 * diameter * (1 - np.cos(pitch.to_numpy()))
        gap = gap + (chord - chord[0]).sum(axis=1)
    signal = pd.DataFrame({"time": wide.index.to_numpy(), "x1": x1.to_numpy(), "x2": x2.to_numpy(), "gap": gap})
    signal.attrs.update(frames_bridged=bridged, initial_gap=float(gap[0]) if len(gap) else math.nan)
    return signal


def detect_collisions(signal: pd.DataFrame, eps: float | None = None, merge_radius: float | None = None,
                      fit_samples: int | None = None, case=0, method: str | None = None,
                      apex_tolerance: float | None = None, options: DetectionOptions = PAPER_DETECTION):
    """Collisions from a ``gap_signal`` table, by the paper's method (Sec. II C) or with a
    sub-sample refinement of it (``DetectionOptions``: eps, merge_radius, fit_samples, method,
    apex_tolerance; the keywords, where given, change ``options``).

    method="paper": a contact is a run of samples with s(t) ≤ eps (default 3 mm); the collision
    time is the sample of smallest gap in the run. The paper then confirmed events on video,
    which is not done here, so approaches closer than eps that never touch count as collisions.
    method="apex": each such run is tested for contact: lines fitted to the gap over the
    ``fit_samples`` samples before and after its smallest sample must close and open, and meet
    (the V's apex) at a gap ≤ apex_tolerance [m]; a smooth near miss has its apex near its
    minimum gap and is rejected. The collision time is the apex time (between samples).
    In both, contacts within ``merge_radius`` (2 s) of the first of a group are merged into one
    collision, the one that came closest (smallest gap, or apex gap), and each disk's velocity is
    the slope of a linear fit of its displacement over the ``fit_samples`` (10) samples before the
    contact; V_col = ½|V1 − V2| (Eq. 3).
    Returns (events, summary row) with the columns of ``simulate``'s events and summary.
    """
    changes = {name: value for name, value in (("eps", eps), ("merge_radius", merge_radius), ("fit_samples", fit_samples),
                                               ("method", method), ("apex_tolerance", apex_tolerance)) if value is not None}
    options = options.replace(**changes)
    eps, merge_radius, fit_samples = options.eps, options.merge_radius, options.fit_samples
    method, apex_tolerance = options.method, options.apex_tolerance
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
                 log=None, options: DetectionOptions = PAPER_DETECTION) -> pd.DataFrame:
    """One row per run: measured run, n_collisions, f_col, v_col_mean, v_col_max, t_first, regime
    (from the tracks by ``gap_signal`` and ``detect_collisions`` with ``options``, the paper's
    Sec. II C by default; ``eps`` and ``method``, where given, change it), record_fraction (frames
    read / announced), frames_bridged (lost samples filled in), initial_gap (the tracker's gap at
    the first frame [m]) and, with ``simulate_runs``, the same from ``simulate`` (the fitted
    envelope where a probe file is given) sampled at the tracker's rate, with ``noise`` [m] added,
    and put through the same detection, as sim_... columns; envelope fit columns fit_.... With
    ``figure_run`` and ``out``, a Fig. 4-style gap figure of that run. A run whose tracker gap at
    the first frame is more than INITIAL_GAP_WARNING from its s0 is named to ``log``.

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
        signal = gap_signal(tracks, float(run["s0"]), bodies, direction, float(run["diameter"]), options)
        events, measured = detect_collisions(signal, case=run["run"], options=options)
        if log is not None and abs(signal.attrs["initial_gap"] - run["s0"]) > INITIAL_GAP_WARNING:
            log(f"run {run['run']}: the tracker puts the disks {1000 * signal.attrs['initial_gap']:.1f} mm apart at the "
                f"first frame, the run sheet says s0 = {1000 * run['s0']:.1f} mm: check the bodies' order, --direction "
                "and the diameter, or whether the record starts mid-surge")
        if figure_run is not None and out is not None and str(run["run"]) == str(figure_run):
            figures.gap_figure(signal, events, Path(out) / f"gap_{run['run']}.png", options.eps,
                               f"run {run['run']}: gap and detected collisions")
        row = {"run": run["run"], **measured, "record_fraction": fraction,
               "frames_bridged": signal.attrs["frames_bridged"], "initial_gap": signal.attrs["initial_gap"]}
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
            _, sim = detect_collisions(simulated, case=run["run"], options=options)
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
