"""Basin files as the instruments write them: hand-written excerpts of a two-body Qualisys 6D TSV
export and of a four-channel wave-probe file (tests/data), the writers' layouts, and cut files."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from floewarp import experiments as ex

DATA = Path(__file__).resolve().parent / "data"
QTM = DATA / "qtm_two_bodies_excerpt.tsv"
PROBES = DATA / "probes_four_channels_excerpt.txt"


def test_qtm_excerpt_reads_as_qtm_writes_it():
    """The first rows of a real-layout export: body names with spaces ('Ice 2 V2', 'Ice 3'), a column
    row with no empty field between bodies and a trailing tab, data rows with one empty field
    between bodies and a trailing empty field, CRLF, a two-value TIME_STAMP and a lost frame. Each
    body's X is read from its own block (mm -> m, degrees -> rad); the lost frame is NaN; the
    layout is reported; the excerpt (6 of 12 001 frames) is read with a warning saying so."""
    with pytest.warns(ex.MeasurementWarning, match=r"holds 6 of the 12001 frames .*0\.05 % of the record"):
        tracks = ex.read_qtm_tsv(QTM)
    assert tracks.attrs["bodies"] == ["Ice 2 V2", "Ice 3"] and tracks.attrs["layout"] == "separated"
    assert "one empty field between bodies" in tracks.attrs["layout_description"]
    assert tracks.attrs["time_stamp"] == "2016-05-24, 14:31:07.250"
    assert tracks.attrs["time_stamp_seconds"] == pytest.approx(18563.0844174)
    assert tracks.attrs["frames_read"] == 6 and tracks.attrs["frames_announced"] == 12001
    first = tracks[tracks["body"] == "Ice 2 V2"].set_index("frame")
    second = tracks[tracks["body"] == "Ice 3"].set_index("frame")
    np.testing.assert_allclose(first.loc[[1, 2, 3, 5, 6], "x"], [1.203518, 1.203521, 1.203530, 1.203551, 1.203566], rtol=0, atol=1e-12)
    np.testing.assert_allclose(second["x"], [1.623488, 1.623486, 1.623479, 1.623470, 1.623458, 1.623443], rtol=0, atol=1e-12)
    np.testing.assert_allclose(second.loc[1, ["y", "z"]].to_numpy(float), [-0.010771, 0.015982], atol=1e-12)
    np.testing.assert_allclose(first.loc[1, "yaw"], np.radians(179.420), atol=1e-12)
    np.testing.assert_allclose(second.loc[1, "residual"], 0.000912, atol=1e-12)
    assert first.loc[4, ["x", "pitch", "residual"]].isna().all() and np.isfinite(second.loc[4, "x"])
    np.testing.assert_allclose(first["time"], [0, 0.005, 0.01, 0.015, 0.02, 0.025])


@pytest.mark.filterwarnings("ignore::floewarp.measurement_files.MeasurementWarning")
def test_qtm_row_that_fits_neither_layout_names_its_line(tmp_path):
    """A data row with a field too many fits neither layout: the error names the file, the line and
    both field counts the column row allows. A row that lost its empty field between the bodies
    (so that its second body starts one field early) is refused, naming the line and the field."""
    lines = QTM.read_bytes().decode().split("\r\n")
    extra = list(lines)
    extra[13] = extra[13].replace("\t\t1623.479", "\t\t0.5\t1623.479")
    path = tmp_path / "extra.tsv"
    path.write_bytes("\r\n".join(extra).encode())
    with pytest.raises(ex.MeasurementFileError, match=r"extra.tsv:14: 37 fields; .* 34 fields \(aligned\) or 35"):
        ex.read_qtm_tsv(path)
    shifted = list(lines)
    shifted[13] = shifted[13].replace("\t\t1623.479", "\t1623.479")
    path = tmp_path / "shifted.tsv"
    path.write_bytes("\r\n".join(shifted).encode())
    with pytest.raises(ex.MeasurementFileError, match=r"shifted.tsv:14: the field between bodies before 'Ice 3'"):
        ex.read_qtm_tsv(path)


def test_header_only_and_cut_exports(tmp_path):
    """A QTM export cut after its column row (header only) raises an error saying so; one cut a
    few kilobytes in reads what it holds and warns with how much of the record that is."""
    text = QTM.read_bytes().decode()
    header_only = tmp_path / "header.tsv"
    header_only.write_bytes("\r\n".join(text.split("\r\n")[:11]).encode() + b"\r\n")
    with pytest.raises(ex.MeasurementFileError, match="header only"):
        ex.read_qtm_tsv(header_only)
    cut = tmp_path / "cut.tsv"
    cut.write_bytes(text.encode()[:2000])
    with pytest.warns(ex.MeasurementWarning) as caught:
        tracks = ex.read_qtm_tsv(cut)
    messages = [str(w.message) for w in caught]
    assert any("truncated last line" in m for m in messages)
    assert any(f"holds {tracks.attrs['frames_read']} of the 12001 frames" in m for m in messages)
    assert 0 < tracks.attrs["frames_read"] < 6 and tracks.attrs["record_fraction"] < 0.001


def test_qtm_writer_writes_the_real_layout_and_the_old_one_still_reads(tmp_path):
    """write_qtm_tsv writes QTM's layout (checked field by field on its text), and files in the
    older aligned layout (an empty column between bodies in the column row too) read the same."""
    t = np.arange(0, 1, 0.005)
    positions = {"Ice 2 V2": 0.01 * np.sin(2 * np.pi * t), "Ice 3": 0.42 + 0.01 * np.cos(2 * np.pi * t)}
    path = ex.write_qtm_tsv(tmp_path / "new.tsv", t, positions)
    raw = path.read_bytes()
    assert raw.count(b"\r\n") == raw.count(b"\n")
    lines = raw.decode().split("\r\n")
    assert lines[7].split("\t")[0] == "TIME_STAMP" and len(lines[7].split("\t")) == 3
    columns = lines[10].split("\t")
    assert columns[-1] == "" and columns[18] == "Ice 3 X" and columns[2] == "Ice 2 V2 X"
    row = lines[11].split("\t")
    assert len(row) == len(columns) + 1 and row[18] == "" and row[-1] == ""
    new = ex.read_qtm_tsv(path)
    old = ex.read_qtm_tsv(ex.write_qtm_tsv(tmp_path / "old.tsv", t, positions, layout="aligned"))
    assert new.attrs["layout"] == "separated" and old.attrs["layout"] == "aligned"
    pd.testing.assert_frame_equal(new, old)
    np.testing.assert_allclose(new[new["body"] == "Ice 3"]["x"], positions["Ice 3"], atol=5.1e-7)


def test_probe_excerpt_reads_channels_named_with_spaces():
    """The first rows of a four-channel probe file: a '#' header with blank lines, channel lines
    whose names contain spaces, quoted VARIABLES with a trailing space, POINT zones, rows ending in
    a space and CRLF. Elevation = (V − zero) × gain, gains in mm/V, for every channel."""
    probes = ex.read_probes(PROBES)
    assert probes.attrs["channels"] == ["Ch0_Incident WP", "Ch1_Phase WP", "Ch2_WP1", "Ch3_WP2"]
    assert probes.attrs["descriptions"]["Ch0_Incident WP"] == "Moving 5.7187(x - zero)"
    assert probes.attrs["gain"]["Ch3_WP2"] == 5.755 and probes.attrs["zero"]["Ch1_Phase WP"] == 1.9876
    assert probes.attrs["samples"] == 6 and "Sample Rate: 100 Hz" in probes.attrs["header"]
    last = probes[probes["time"] == 0.05].set_index("channel")["elevation"]
    expected = {"Ch0_Incident WP": (2.1322 - 2.1043) * 5.7187, "Ch1_Phase WP": (1.9751 - 1.9876) * 5.6934,
                "Ch2_WP1": (2.2643 - 2.2501) * 5.8012, "Ch3_WP2": (1.9921 - 2.0017) * 5.7550}
    for channel, millimetres in expected.items():
        np.testing.assert_allclose(last[channel], millimetres / 1000, rtol=1e-12, atol=1e-15)


def test_probe_files_cut_or_without_data(tmp_path):
    """A probe file cut in its last row drops that row with a warning; one without data rows, or
    whose row has the wrong number of fields in the middle, raises an error naming the line."""
    text = PROBES.read_bytes().decode()
    cut = tmp_path / "cut.txt"
    cut.write_bytes(text.encode()[:-20])
    with pytest.warns(ex.MeasurementWarning, match="truncated last row"):
        assert ex.read_probes(cut).attrs["samples"] == 5
    empty = tmp_path / "empty.txt"
    empty.write_bytes(text.split('ZONE T="Data" F=POINT ')[0].encode() + b'ZONE T="Data" F=POINT \r\n')
    with pytest.raises(ex.MeasurementFileError, match="no rows"):
        ex.read_probes(empty)
    bad = tmp_path / "bad.txt"
    lines = text.split("\r\n")
    lines[23] = "0.020000 2.109800 1.985200 2.252600 "
    bad.write_bytes("\r\n".join(lines).encode())
    with pytest.raises(ex.MeasurementFileError, match=r"bad.txt:24: 4 fields; VARIABLES names 5"):
        ex.read_probes(bad)


def test_probe_writer_writes_the_real_layout(tmp_path):
    """write_probes writes the acquisition software's layout: blank lines in the header, quoted
    VARIABLES with a trailing space, 'ZONE T=... F=POINT ' zones, a blank line between zones, rows
    ending in ' \\r\\n'; and it reads back."""
    t = np.arange(0, 2, 0.01)
    eta = {"Ch0_Incident WP": 0.02 * np.sin(2 * np.pi * t), "Ch2_WP1": 0.01 * np.cos(2 * np.pi * t)}
    path = ex.write_probes(tmp_path / "p.txt", t, eta)
    lines = path.read_bytes().decode().split("\r\n")
    assert "" in lines[:12]
    assert 'VARIABLES="Time" "Ch0_Incident WP" "Ch2_WP1" ' in lines
    assert 'ZONE T="Calibration" F=POINT ' in lines and 'ZONE T="Data" F=POINT ' in lines
    assert lines[lines.index('TITLE="Data"') - 1] == ""
    assert lines[-2].endswith(" ") and lines[-1] == ""
    table = ex.read_probes(path)
    np.testing.assert_allclose(table[table["channel"] == "Ch2_WP1"]["elevation"], eta["Ch2_WP1"], atol=1.1e-8)


@pytest.mark.filterwarnings("ignore::floewarp.measurement_files.MeasurementWarning")
def test_analysis_refuses_a_cut_record_unless_asked(tmp_path):
    """Analysing a run whose tracker file holds a fraction of its record is refused with that
    fraction named (it would give too few collisions, e.g. regime I); allow_partial analyses it
    and records the fraction."""
    sheet = pd.DataFrame({"run": ["r1"], "tracks": [QTM.name], "frequency": [1.0], "amplitude": [0.0172], "s0": [0.02]})
    with pytest.raises(ex.MeasurementFileError, match=r"run r1: .* holds 6 of the 12001 frames .*0\.05 %"):
        ex.analyze_runs(sheet, DATA)
    table = ex.analyze_runs(sheet, DATA, allow_partial=True)
    assert table["record_fraction"].iloc[0] == pytest.approx(6 / 12001)
