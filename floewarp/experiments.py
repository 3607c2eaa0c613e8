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

from . import figures, measures
from .engine import simulate
from .measures import collision_frequency, regime_of
from .measurement_files import (MeasurementFileError, MeasurementWarning, QTM_FIELDS, QTM_LAYOUTS, TRACK_COLUMNS,
                                read_probes, read_qtm_tsv, write_probes, write_qtm_tsv)

__all__ = ["EnvelopeFit", "MeasurementFileError", "MeasurementWarning", "QTM_FIELDS", "QTM_LAYOUTS", "RUNSHEET_COLUMNS",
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
    and is solved by least squares. Returns an ``EnvelopeFit``: a dict of the input columns
    amplitude [m], t_s [s], beta and phase [rad] that ``simulate`` takes as they are, with the
    fit's alpha = a_m / t_s^β and its rms residual [m] as attributes.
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


RUNSHEET_COLUMNS = ("run", "tracks", "probes", "frequency", "amplitude", "s0")
#: Allowed ranges of the options of ``analyze_runs``: (low, high, unit).
ANALYSIS_OPTION_RANGES = {"eps": (0.0, 0.1, "m"), "noise": (0.0, 0.1, "m"), "merge_radius": (0.0, 60.0, "s")}


def check_analysis_options(direction=1, eps=0.003, method="paper", noise=0.0, merge_radius=2.0) -> None:
    """ValueError naming the option for a direction other than ±1, an unknown method, or eps,
    noise or merge_radius outside ``ANALYSIS_OPTION_RANGES``."""
    if direction not in (1, -1):
        raise ValueError(f"option 'direction' = {direction!r}: use +1 (tracker x with the waves) or -1")
    if method not in ("paper", "apex"):
        raise ValueError(f"option 'method' = {method!r}: use 'paper' or 'apex'")
    for name, value in (("eps", eps), ("noise", noise), ("merge_radius", merge_radius)):
        low, high, unit = ANALYSIS_OPTION_RANGES[name]
        if not (isinstance(value, (int, float, np.floating)) and math.isfinite(value) and low <= value <= high):
            raise ValueError(f"option '{name}' = {value!r} out of range; allowed [{low:g}, {high:g}] {unit}")


def check_runsheet(runsheet: pd.DataFrame, base: Path = Path(".")) -> pd.DataFrame:
    """The run sheet with its checks done: required columns, unique run labels, numbers in range
    (frequency > 0 Hz, amplitude ≥ 0 m, s0 > 0 m) and files that exist; ValueError or
    MeasurementFileError naming the column, the runs and the files otherwise."""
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
    for name, low, low_open, unit in (("frequency", 0.0, True, "Hz"), ("amplitude", 0.0, False, "m"), ("s0", 0.0, True, "m")):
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


def analyze_runs(runsheet: pd.DataFrame, base: Path = Path("."), direction: int = 1, eps: float = 0.003,
                 simulate_runs: bool = False, device: str = "cpu", bodies=None, method: str = "paper",
                 noise: float = 0.0, figure_run=None, out: Path | None = None, allow_partial: bool = False,
                 log=None) -> pd.DataFrame:
    """One row per run: measured run, n_collisions, f_col, v_col_mean, v_col_max, t_first, regime
    (from the tracks by ``detect_collisions``), record_fraction (frames read / announced) and,
    with ``simulate_runs``, the same from ``simulate`` (the fitted envelope where a probe file is
    given) sampled at the tracker's rate, with ``noise`` [m] added, and put through the same
    detection, as sim_... columns; envelope fit columns fit_.... With ``figure_run`` and ``out``,
    a Fig. 4-style gap figure of that run.

    Everything is checked before any file is analysed: the options, the run sheet, that its files
    exist and that ``figure_run`` is one of its runs. A tracker file that holds less than the
    frames its header announces is refused (MeasurementFileError stating how much it holds)
    unless ``allow_partial``. ``log`` receives one line per run (file layout, frames)."""
    check_analysis_options(direction, eps, method, noise)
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
        signal = gap_signal(tracks, float(run["s0"]), bodies, direction)
        events, measured = detect_collisions(signal, eps=eps, case=run["run"], method=method)
        if figure_run is not None and out is not None and str(run["run"]) == str(figure_run):
            figures.gap_figure(signal, events, Path(out) / f"gap_{run['run']}.png", eps,
                               f"run {run['run']}: gap and detected collisions")
        row = {"run": run["run"], **measured, "record_fraction": fraction}
        inputs = {"frequency": float(run["frequency"]), "amplitude": float(run["amplitude"]), "s0": float(run["s0"]),
                  "duration": float(signal["time"].iloc[-1])}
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
            simulated = gap_signal(simulated_tracks(result, run["run"], noise=noise), inputs["s0"])
            _, sim = detect_collisions(simulated, eps=eps, case=run["run"], method=method)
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
