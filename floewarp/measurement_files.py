"""Basin measurement files: Qualisys Track Manager 6D TSV exports and wave-probe ASCII files.

File formats only: readers into tidy tables (SI units) and writers of the same layouts. The
analysis of what they hold (gap signal, collision detection, surge, envelope fit) is in
``floewarp.experiments``.

**QTM 6D TSV**, as Qualisys Track Manager writes it: header lines ``KEY<TAB>value...``
(``NO_OF_FRAMES``, ``FREQUENCY``, ``NO_OF_BODIES``, ``BODY_NAMES`` with one tab-separated name
per body, names that may contain spaces, ``TIME_STAMP`` with a date-time and a seconds value,
``DATA_INCLUDED 6D``), then a column row ``Frame Time <body> X Y Z Roll Pitch Yaw Residual
Rot[0] ... Rot[8] <next body> X ...`` with no empty field between bodies and a trailing tab,
then one data row per frame with **one empty field between bodies** and a trailing empty field.
Lines end in CRLF. Positions and residuals are in mm, angles in degrees. Files whose data rows
line up with the column row (older exports, and this package's writer before 0.2) are read too;
which layout was found is in ``attrs["layout"]``.

**Wave-probe ASCII** (Tecplot-like POINT zones), as the acquisition software writes it: a ``#``
header of about a dozen lines, some blank, among them one line per channel
(``# Ch0_Incident WP   Moving   5.7187(x - zero)``; names may contain spaces), then
``TITLE="Calibration"``, ``VARIABLES="Time" "Ch0_Incident WP" ...`` (quoted, trailing space),
``ZONE T="Calibration" F=POINT`` and two rows: ``0.000000`` and each channel's zero [V], then
``1.000000`` and each channel's gain [mm/V]; a blank line, ``TITLE="Data"``, the same
``VARIABLES``, ``ZONE T="Data" F=POINT``, and rows of time [s] and one value [V] per channel.
Rows end with a space and CRLF.
"""

from __future__ import annotations

import gzip
import math
import shlex
import warnings
from pathlib import Path

import numpy as np
import pandas as pd

QTM_REQUIRED = ("NO_OF_FRAMES", "FREQUENCY", "NO_OF_BODIES", "BODY_NAMES", "DATA_INCLUDED")
QTM_FIELDS = ("X", "Y", "Z", "Roll", "Pitch", "Yaw", "Residual") + tuple(f"Rot[{i}]" for i in range(9))
TRACK_COLUMNS = ("frame", "time", "body", "x", "y", "z", "roll", "pitch", "yaw", "residual")
#: Layouts of a QTM 6D TSV file's data rows.
QTM_LAYOUTS = {
    "separated": "QTM 6D TSV: one empty field between bodies in the data rows, none in the column row",
    "aligned": "QTM 6D TSV: data rows aligned with the column row",
}


class MeasurementFileError(ValueError):
    """A measurement file that cannot be read; the message names the file, line and field."""


class MeasurementWarning(UserWarning):
    """A measurement file that was read but holds less than it announces (cut, lost lines)."""


def _lines(path: Path) -> list[str]:
    """The file's lines (LF or CRLF; ``.gz`` files are decompressed). A last line without its line
    end is marked by a trailing None entry: the file was cut while it was written."""
    path = Path(path)
    try:
        raw = gzip.decompress(path.read_bytes()) if path.suffix == ".gz" else path.read_bytes()
    except FileNotFoundError:
        raise MeasurementFileError(f"{path}: no such file") from None
    except (OSError, EOFError) as error:
        raise MeasurementFileError(f"{path}: cannot read: {getattr(error, 'strerror', None) or error}") from None
    text = raw.decode("utf-8", errors="replace").lstrip("\ufeff")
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


def _warn(message: str, warnings_list: list[str]):
    warnings_list.append(message)
    warnings.warn(message, MeasurementWarning, stacklevel=3)


def _qtm_header(lines, path):
    """(header dict of key -> values, index of the column row)."""
    header: dict[str, list[str]] = {}
    line_no = 0
    while line_no < len(lines) and not lines[line_no].startswith("Frame"):
        fields = lines[line_no].split("\t")
        if fields[0].strip():
            values = [f.strip() for f in fields[1:]]
            while values and values[-1] == "":
                values.pop()
            header[fields[0].strip()] = values
        line_no += 1
    missing = [key for key in QTM_REQUIRED if key not in header]
    if missing:
        raise MeasurementFileError(f"{path}: header lacks {missing} (a QTM 6D TSV export has {list(QTM_REQUIRED)})")
    if line_no == len(lines):
        raise MeasurementFileError(f"{path}: no column row starting with 'Frame' after the header (header only?)")
    if header["DATA_INCLUDED"][:1] != ["6D"]:
        raise MeasurementFileError(f"{path}: DATA_INCLUDED is {header['DATA_INCLUDED']}, expected 6D")
    return header, line_no


def read_qtm_tsv(path) -> pd.DataFrame:
    """Read a Qualisys Track Manager 6D TSV export into a tidy table.

    Returns one row per frame and body: frame, time [s], body, x, y, z [m], roll, pitch, yaw
    [rad], residual [m]. Lost frames (empty or NaN cells) are NaN. Each body's block of columns
    is found by its name in the column row (``<name> X``), then the data rows' extra empty field
    between bodies is allowed for; every row's field count is checked against the layout found,
    and a row that fits neither raises MeasurementFileError naming the line.

    ``attrs``: frequency [Hz], bodies, missing_bodies (named in BODY_NAMES without columns),
    layout (``QTM_LAYOUTS`` key) and layout_description, frames_announced (NO_OF_FRAMES),
    frames_read, record_fraction (read / announced), description, time_stamp and
    time_stamp_seconds, warnings, source. A cut file (fewer frames than NO_OF_FRAMES, or a cut
    last line) is read and reported with a MeasurementWarning stating how much of the record it
    holds; a file with no frame at all raises MeasurementFileError. CRLF or LF; ``.gz`` too.
    """
    lines = _lines(path)
    cut = lines[-1] is None
    lines = [line for line in lines if line is not None]
    header, column_index = _qtm_header(lines, path)
    frequency = _number(header["FREQUENCY"][0] if header["FREQUENCY"] else "", path, 0, "FREQUENCY")
    announced_value = _number(header["NO_OF_FRAMES"][0] if header["NO_OF_FRAMES"] else "", path, 0, "NO_OF_FRAMES")
    announced = int(announced_value) if math.isfinite(announced_value) else 0
    bodies = [b for b in header["BODY_NAMES"] if b]
    columns = lines[column_index].split("\t")
    if columns and columns[-1] == "":
        columns = columns[:-1]  # the trailing tab
    column_line = column_index + 1
    if "Time" not in columns:
        raise MeasurementFileError(f"{path}:{column_line}: column row lacks 'Time'")
    time_index = columns.index("Time")
    starts = {body: columns.index(f"{body} X") for body in bodies if f"{body} X" in columns}
    missing_bodies = [b for b in bodies if b not in starts]
    order = sorted(starts, key=starts.get)
    for body in order:
        block = columns[starts[body] + 1: starts[body] + len(QTM_FIELDS)]
        if block != list(QTM_FIELDS[1:]):
            raise MeasurementFileError(f"{path}:{column_line}: the columns after '{body} X' are {block}, "
                                       f"expected {list(QTM_FIELDS[1:])}")
    separators = max(len(order) - 1, 0)
    expected = {"aligned": len(columns), "separated": len(columns) + separators}
    data = [(i + 1, line) for i, line in enumerate(lines) if i > column_index and line.strip()]
    warnings_list: list[str] = []
    layout = None
    rows = []
    for position, (number, line) in enumerate(data):
        last = position == len(data) - 1
        fields = line.split("\t")
        counts = {len(fields)} | ({len(fields) - 1} if fields and fields[-1] == "" else set())
        fits = [name for name, count in expected.items() if count in counts]
        if layout is None and fits:
            layout = "separated" if "separated" in fits and separators else fits[0]
        if layout is None or layout not in fits:
            if last:
                _warn(f"{path}:{number}: truncated last line dropped ({len(fields)} fields)", warnings_list)
                continue
            raise MeasurementFileError(
                f"{path}:{number}: {len(fields)} fields; the column row has {len(columns)} names, so a data row "
                f"has {expected['aligned']} fields (aligned) or {expected['separated']} (one empty field between "
                f"{len(order)} bodies, as QTM writes), plus an optional trailing empty field"
                + (f"; the rows above are {layout}" if layout else ""))
        if cut and last:
            _warn(f"{path}:{number}: truncated last line dropped", warnings_list)
            continue
        try:
            frame = int(_number(fields[0], path, number, "Frame"))
            time = _number(fields[time_index], path, number, "Time")
            values = {}
            for k, body in enumerate(order):
                start = starts[body] + (k if layout == "separated" else 0)
                if layout == "separated" and k and fields[start - 1].strip():
                    raise MeasurementFileError(f"{path}:{number}: the field between bodies before '{body}' holds "
                                               f"{fields[start - 1]!r}; it should be empty")
                values[body] = [_number(fields[start + i], path, number,
                                        f"{body} {QTM_FIELDS[i]}" if i == 0 else f"{body} {QTM_FIELDS[i]}")
                                for i in range(7)]
        except MeasurementFileError:
            if last:
                _warn(f"{path}:{number}: truncated last line dropped", warnings_list)
                continue
            raise
        for body, (x, y, z, roll, pitch, yaw, residual) in values.items():
            rows.append((frame, time, body, x / 1000, y / 1000, z / 1000, math.radians(roll), math.radians(pitch),
                         math.radians(yaw), residual / 1000))
    frames_read = len(rows) // max(len(order), 1)
    if frames_read == 0:
        raise MeasurementFileError(f"{path}: no frames after the column row (NO_OF_FRAMES says {announced}): "
                                   "the export holds its header only")
    if announced > 0 and frames_read < announced:
        _warn(f"{path}: holds {frames_read} of the {announced} frames NO_OF_FRAMES announces "
              f"({100 * frames_read / announced:.2f} % of the record, {frames_read / frequency:.2f} s at {frequency:g} Hz)",
              warnings_list)
    table = pd.DataFrame(rows, columns=TRACK_COLUMNS)
    stamp = header.get("TIME_STAMP", [])
    table.attrs.update(frequency=frequency, bodies=order, missing_bodies=missing_bodies, layout=layout,
                       layout_description=QTM_LAYOUTS[layout], frames_announced=announced, frames_read=frames_read,
                       record_fraction=frames_read / announced if announced > 0 else 1.0,
                       description=" ".join(header.get("DESCRIPTION", [])), time_stamp=stamp[0] if stamp else "",
                       time_stamp_seconds=float(stamp[1]) if len(stamp) > 1 else math.nan,
                       warnings=warnings_list, source=str(path))
    return table


def write_qtm_tsv(path, time, positions: dict, frequency=200.0, crlf=True, lost_frames=(), truncate_last=False,
                  extra_bodies=(), layout="separated") -> Path:
    """Write a QTM 6D TSV export as QTM writes it: ``positions`` maps body name (spaces allowed)
    to x along the tracker's axis [m] per sample of ``time`` [s]; y = 0, z = 15 mm, angles 0.

    The column row has no empty field between bodies and a trailing tab; each data row has one
    empty field between bodies and a trailing empty field (``layout="aligned"`` writes the older
    layout, rows aligned with the columns); CRLF line ends unless ``crlf=False``. ``lost_frames``
    (indices) are written as empty cells; ``extra_bodies`` are named in BODY_NAMES without
    columns; ``truncate_last`` cuts the last line in the middle of a number."""
    if layout not in QTM_LAYOUTS:
        raise ValueError(f"layout = {layout!r}: use one of {sorted(QTM_LAYOUTS)}")
    bodies = list(positions)
    names = bodies + list(extra_bodies)
    end = "\r\n" if crlf else "\n"
    lines = [f"NO_OF_FRAMES\t{len(time)}", "NO_OF_CAMERAS\t8", f"NO_OF_BODIES\t{len(names)}", f"FREQUENCY\t{frequency:g}",
             "NO_OF_ANALOG\t0", "ANALOG_FREQUENCY\t0", "DESCRIPTION\t--", "TIME_STAMP\t2016-06-01, 12:00:00.000\t8731.05123",
             "DATA_INCLUDED\t6D", "BODY_NAMES\t" + "\t".join(names)]
    columns = ["Frame", "Time"]
    for body in bodies:
        columns += [f"{body} X"] + list(QTM_FIELDS[1:])
    gap = [""] if layout == "separated" else []
    lines.append("\t".join(columns) + ("\t" if layout == "separated" else ""))
    lost = set(lost_frames)
    for n, t in enumerate(time):
        fields = [str(n + 1), f"{t:.3f}"]
        for i, body in enumerate(bodies):
            if i:
                fields += gap
            if n in lost:
                fields += [""] * len(QTM_FIELDS)
            else:
                fields += [f"{1000 * positions[body][n]:.3f}", "0.000", "15.000", "0.000", "0.000", "0.000", "0.500"]
                fields += ["1.000000", "0.000000", "0.000000", "0.000000", "1.000000", "0.000000", "0.000000",
                           "0.000000", "1.000000"]
        lines.append("\t".join(fields) + ("\t" if layout == "separated" else ""))
    text = end.join(lines) + end
    if truncate_last:  # the writer stopped half-way through the last line
        text = text[: len(text) - len(end) - len(lines[-1]) // 2]
    Path(path).write_text(text, encoding="utf-8", newline="")
    return Path(path)


def _quoted(text: str) -> list[str]:
    """The quoted names of a VARIABLES= line."""
    try:
        return shlex.split(text.split("=", 1)[1])
    except ValueError as error:
        raise MeasurementFileError(f"unbalanced quotes in {text!r}: {error}") from None


def read_probes(path, gain_unit: float = 1e-3) -> pd.DataFrame:
    """Read a wave-probe ASCII file (Tecplot-like POINT zones) into a tidy table.

    Returns one row per sample and channel: time [s], channel (as named in VARIABLES, spaces
    allowed), elevation [m] = (V − zero) × gain × ``gain_unit`` (gains in mm/V: 1e-3 m per mm).
    ``attrs``: zero [V] and gain per channel, descriptions (from the ``#`` channel lines), header
    (the other ``#`` lines), samples, warnings, source. A cut last row is dropped with a
    MeasurementWarning; a file without data rows, without a calibration zone of two rows, or
    with a row of the wrong field count raises MeasurementFileError naming the line.
    """
    lines = _lines(path)
    cut = lines[-1] is None
    lines = [line for line in lines if line is not None]
    comments = []
    variables: dict[str, list[str]] = {}
    zone = None
    calibration, data = [], []
    warnings_list: list[str] = []
    numeric = [i for i, raw in enumerate(lines) if raw.strip() and raw.strip()[0] in "+-.0123456789"]
    last_numeric = numeric[-1] if numeric else -1
    for index, raw in enumerate(lines):
        number = index + 1
        line = raw.strip()
        if not line:
            continue
        if line.startswith("#"):
            comments.append(line[1:].strip())
            continue
        upper = line.upper()
        if upper.startswith("TITLE"):
            zone = line.split("=", 1)[1].strip().strip('"').lower() if "=" in line else None
            if zone not in ("calibration", "data"):
                raise MeasurementFileError(f"{path}:{number}: unknown zone {line!r}; expected TITLE=\"Calibration\" or TITLE=\"Data\"")
            continue
        if upper.startswith("VARIABLES"):
            if zone is None:
                raise MeasurementFileError(f"{path}:{number}: VARIABLES before any TITLE= zone")
            try:
                variables[zone] = _quoted(line)
            except MeasurementFileError as error:
                raise MeasurementFileError(f"{path}:{number}: {error}") from None
            continue
        if upper.startswith("ZONE"):
            continue
        if zone is None or zone not in variables:
            raise MeasurementFileError(f"{path}:{number}: numbers before a TITLE= zone and its VARIABLES line")
        names = variables[zone]
        fields = line.replace(",", " ").split()
        if len(fields) != len(names):
            if zone == "data" and index == last_numeric:
                _warn(f"{path}:{number}: truncated last row dropped ({len(fields)} of {len(names)} fields)", warnings_list)
                continue
            raise MeasurementFileError(f"{path}:{number}: {len(fields)} fields; VARIABLES names {len(names)} "
                                       f"({names[0]!r} and {len(names) - 1} channels)")
        if cut and index == last_numeric:
            _warn(f"{path}:{number}: truncated last row dropped", warnings_list)
            continue
        values = [_number(f, path, number, names[i]) for i, f in enumerate(fields)]
        (calibration if zone == "calibration" else data).append(values)
    if "data" not in variables:
        raise MeasurementFileError(f"{path}: no TITLE=\"Data\" zone with a VARIABLES line")
    channels = variables["data"][1:]
    if not channels:
        raise MeasurementFileError(f"{path}: VARIABLES names no channel after {variables['data'][:1]}")
    if variables.get("calibration", variables["data"]) != variables["data"]:
        raise MeasurementFileError(f"{path}: the Calibration and Data zones name different VARIABLES: "
                                   f"{variables['calibration']} and {variables['data']}")
    if len(calibration) != 2:
        raise MeasurementFileError(f"{path}: the Calibration zone needs 2 rows (zero, gain), found {len(calibration)}")
    if not data:
        raise MeasurementFileError(f"{path}: the Data zone holds no rows (header only?)")
    descriptions, header = {}, []
    for comment in comments:
        owner = max((c for c in channels if comment.startswith(c)), key=len, default=None)
        if owner is not None:
            descriptions[owner] = " ".join(comment[len(owner):].split())
        elif comment:
            header.append(comment)
    zero, gain = np.array(calibration[0][1:]), np.array(calibration[1][1:])
    samples = np.array(data)
    elevation = (samples[:, 1:] - zero) * gain * gain_unit
    table = pd.DataFrame({"time": np.repeat(samples[:, 0], len(channels)),
                          "channel": np.tile(channels, len(samples)),
                          "elevation": elevation.ravel()})
    table.attrs.update(zero=dict(zip(channels, zero)), gain=dict(zip(channels, gain)), descriptions=descriptions,
                       header=header, channels=channels, samples=len(samples), warnings=warnings_list, source=str(path))
    return table


def write_probes(path, time, elevation: dict, zero=None, gain=None, crlf=True) -> Path:
    """Write a wave-probe file as the acquisition software writes it: ``elevation`` maps channel
    (spaces allowed) to η [m] per sample of ``time`` [s], stored as volts through each channel's
    zero [V] and gain [mm/V]: a ``#`` header with blank lines and one line per channel, a
    Calibration zone, a blank line, the Data zone; rows end with a space and CRLF."""
    channels = list(elevation)
    zero = zero or {c: 0.1 * (i + 1) for i, c in enumerate(channels)}
    gain = gain or {c: 20.0 + i for i, c in enumerate(channels)}
    end = "\r\n" if crlf else "\n"
    lines = ["# Wave probe acquisition", "# Date: 01/06/2016  12:00:00", "#", f"# Samples: {len(time)}",
             f"# Sample rate: {1 / np.median(np.diff(time)) if len(time) > 1 else 0:g} Hz", "",
             "# Channel   Mode   Calibration (mm)"]
    lines += [f"# {c}   Moving   {gain[c]:.4f}(x - zero)" for c in channels]
    lines += ["", "# Calibration: row 0 = zero [V], row 1 = gain [mm/V]"]
    variables = "VARIABLES=" + " ".join(f'"{name}"' for name in ["Time"] + channels) + " "
    lines += ['TITLE="Calibration"', variables, 'ZONE T="Calibration" F=POINT ',
              "0.000000 " + " ".join(f"{zero[c]:.6f}" for c in channels) + " ",
              "1.000000 " + " ".join(f"{gain[c]:.6f}" for c in channels) + " ",
              "", 'TITLE="Data"', variables, 'ZONE T="Data" F=POINT ']
    for n, t in enumerate(time):
        lines.append(f"{t:.6f} " + " ".join(f"{zero[c] + 1000 * elevation[c][n] / gain[c]:.6f}" for c in channels) + " ")
    Path(path).write_text(end.join(lines) + end, encoding="utf-8", newline="")
    return Path(path)
