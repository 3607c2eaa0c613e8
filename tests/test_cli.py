"""The command line meets ordinary mistakes: each gives one line naming the file, option or input
and exit code 2, before anything is computed or written; no silent wrong answer; Ctrl-C ends
with one line (and, for sweeps, the command that resumes)."""

import inspect
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp import experiments as ex
from floewarp.cli import build_parser, main


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_a_cases_csv_without_labels_keeps_its_first_column_as_data(tmp_path, capsys):
    """`frequency,amplitude,duration` then rows: the first column is an input, not labels; the 1.2 Hz
    case runs at 1.2 Hz and the rows are numbered."""
    path = tmp_path / "cases.csv"
    path.write_text("frequency,amplitude,duration\n1.2,0.02,10\n0.8,0.01,10\n")
    code, out, err = run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert code == 0, err
    summary = pd.read_parquet(tmp_path / "out" / "summary.parquet")
    assert list(summary.index) == [0, 1] and list(summary["frequency"]) == [1.2, 0.8]
    assert "labels: row numbers" in err


@pytest.mark.parametrize("separator", [";", "\t"])
def test_semicolon_and_tab_separated_csv_are_read_by_column(tmp_path, capsys, separator):
    """A semicolon- or tab-separated file (as European spreadsheets write) is split into its columns,
    and a 'label' column names the cases."""
    path = tmp_path / "cases.csv"
    rows = [["label", "frequency", "amplitude", "duration"], ["p", "1.2", "0.02", "10"], ["q", "0.9", "0.01", "10"]]
    path.write_text("\n".join(separator.join(r) for r in rows) + "\n")
    code, _, err = run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert code == 0, err
    summary = pd.read_parquet(tmp_path / "out" / "summary.parquet")
    assert list(summary.index) == ["p", "q"] and list(summary["frequency"]) == [1.2, 0.9]
    assert list(summary["amplitude"]) == [0.02, 0.01]


@pytest.mark.parametrize("separator", [" ", "|", ":"])
def test_a_file_that_splits_into_no_known_columns_is_refused(tmp_path, capsys, separator):
    """A header separated by something else (spaces, pipes, colons) reads as one column: refused,
    naming it and the separators that are read, instead of every case running at the defaults."""
    path = tmp_path / "cases.csv"
    header = separator.join(["frequency", "amplitude", "duration"])
    path.write_text(f"{header}\n{separator.join(['1.2', '0.02', '10'])}\n")
    code, _, err = run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert code == 2 and f"its header {header!r} reads as one column" in err and "commas, semicolons or tabs" in err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("content, fragment", [
    (None, "does not exist"), ("", "is empty"), ("frequency,amplitude\n", "has a header but no rows"),
])
def test_missing_or_empty_cases_files(tmp_path, capsys, content, fragment):
    """A missing, empty or header-only cases file gives one line naming it, exit 2, no output folder."""
    path = tmp_path / "cases.csv"
    if content is not None:
        path.write_text(content)
    code, _, err = run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert code == 2 and fragment in err and str(path) in err and "Traceback" not in err
    assert not (tmp_path / "out").exists()


def test_a_record_too_long_is_refused_at_once(tmp_path, capsys):
    """duration = 1e9 s is refused before running, naming the case and what to change."""
    path = tmp_path / "cases.csv"
    path.write_text("label,duration\nlong,1e9\n")
    started = time.perf_counter()
    code, _, err = run(capsys, "simulate", path, "--out", tmp_path / "out")
    assert code == 2 and "'long' need at least" in err and "shorten 'duration'" in err
    assert time.perf_counter() - started < 10
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("command", ["simulate", "chain", "analyze", "validate"])
def test_an_unwritable_output_folder_fails_before_computing(tmp_path, capsys, command):
    """--out under a file (not a folder) is found before any computing: one line, exit 2."""
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    cases = tmp_path / "cases.csv"
    cases.write_text("label,frequency\na,1.0\n")
    sheet = tmp_path / "sheet.csv"
    if command == "analyze":
        sheet = ex.example_campaign(tmp_path / "campaign")
    argument = {"simulate": [cases], "chain": [], "analyze": [sheet], "validate": ["--quick"]}[command]
    started = time.perf_counter()
    code, _, err = run(capsys, command, *argument, "--out", blocker / "out")
    assert code == 2 and "not writable" in err and "Traceback" not in err, err
    assert time.perf_counter() - started < 15


@pytest.mark.parametrize("options, fragment", [
    (["--eps", "-1"], "option 'eps' = -1.0 out of range"),
    (["--eps", "0.5"], "option 'eps' = 0.5 out of range"),
    (["--noise", "-0.001"], "option 'noise'"),
    (["--figure", "nosuchrun"], "'nosuchrun' is not a run"),
])
def test_analyze_options_out_of_range_are_refused_before_anything(tmp_path, capsys, options, fragment):
    """Out-of-range analyze options, and a --figure run the sheet does not have, are refused naming
    the option, before any file is analysed or any output folder made (nothing claims a figure
    it never wrote)."""
    sheet = ex.example_campaign(tmp_path / "campaign")
    code, out, err = run(capsys, "analyze", sheet, "--out", tmp_path / "out", *options)
    assert code == 2 and fragment in err, err
    assert not (tmp_path / "out").exists() and "wrote" not in out


def test_analyze_that_fails_leaves_no_empty_folder(tmp_path, capsys):
    """A run whose tracker file is damaged fails with its file and line named, and the output folder
    the command had made is removed again."""
    sheet = ex.example_campaign(tmp_path / "campaign")
    track = tmp_path / "campaign" / "run02.tsv"
    lines = track.read_bytes().split(b"\r\n")
    lines[40] = lines[40].replace(b"\t", b"\tx", 1)
    track.write_bytes(b"\r\n".join(lines))
    code, _, err = run(capsys, "analyze", sheet, "--out", tmp_path / "out")
    assert code == 2 and "run02.tsv:41" in err
    assert not (tmp_path / "out").exists()


def test_analyze_the_example_campaign(tmp_path, capsys):
    """The shipped campaign analyses as the experiments page writes it, with every default: three runs, each
    found body-local and said so, the regimes its runs were made with (II, I, II), the envelope
    fitted, the figure drawn."""
    sheet = ex.example_campaign(tmp_path / "campaign")
    code, out, err = run(capsys, "analyze", sheet, "--out", tmp_path / "out", "--figure", "run01")
    assert code == 0, err
    table = pd.read_parquet(tmp_path / "out" / "runs.parquet")
    assert list(table["regime"]) == ["II", "I", "II"]
    assert (table["gap_convention"] == "body_local").all() and err.count("gap from body-local") == 3
    assert (table["record_fraction"] == 1).all() and table["fit_amplitude"].notna().all()
    assert (tmp_path / "out" / "gap_run01.png").stat().st_size > 10_000
    assert "12001/12001 frames" in err


@pytest.mark.parametrize("flags, fragment", [
    (["--axis", "a_over_s0=0.1:1:4", "--axis", "a_over_s0=0.2:2:4"], "--axis a_over_s0 is given twice"),
    (["--axis", "a_over_s0=abc:1:4"], "--axis a_over_s0: 'abc' is not a number"),
    (["--axis", "a_over_s0=0.1:1:four"], "'four' is not a whole number"),
    (["--fixed", "c_d=lots"], "--fixed c_d: 'lots' is not a number"),
    (["--fixed", "diameter=-1"], "column 'diameter'"),
    (["--device", "cuda:7"], "unknown device 'cuda:7'"),
    (["--rtol", "-1"], "option 'rtol'"),
    (["--fixed", "frequency=1.0"], "'wavelength_over_D' or a dimensional wave, not both"),
    (["--axis", "wavelength_over_D=2:8:3", "--axis", "frequency=0.5,1.0"], "not both"),
])
def test_bad_sweep_settings_are_refused_before_anything_is_written(tmp_path, capsys, flags, fragment):
    """Bad sweep settings give one line naming the flag or input as the user gave it, exit 2, and
    no manifest or output folder: a corrected rerun into the same folder then simply runs."""
    out = tmp_path / "sweep"
    code, _, err = run(capsys, "sweep", "--out", out, "--quiet", *flags)
    assert code == 2 and fragment in err and "Traceback" not in err, err
    assert not out.exists()


def test_sweep_toml_typos_and_non_integer_counts(tmp_path, capsys):
    """A typo in [simulate] names the option (not a Python TypeError); num = 2.5 is refused; after
    the fix the same folder runs."""
    out = tmp_path / "sweep"
    config = tmp_path / "sweep.toml"
    config.write_text("[axes]\na_over_s0 = {start = 0.5, stop = 1.5, num = 2}\nwavelength_over_D = {values = [3.0]}\n"
                      "[simulate]\nrtoll = 1e-6\n")
    code, _, err = run(capsys, "sweep", "--config", config, "--out", out, "--quiet")
    assert code == 2 and "unknown option(s) ['rtoll']" in err and not out.exists()
    config.write_text("[axes]\na_over_s0 = {start = 0.5, stop = 1.5, num = 2.5}\n")
    code, _, err = run(capsys, "sweep", "--config", config, "--out", out, "--quiet")
    assert code == 2 and "num = 2.5 must be a whole number" in err and not out.exists()
    config.write_text("[axes]\na_over_s0 = {start = 0.5, stop = 1.5, num = 2}\nwavelength_over_D = {values = [3.0]}\n"
                      "[simulate]\nrtol = 1e-6\nmax_step_periods = 0.125\n")
    code, _, err = run(capsys, "sweep", "--config", config, "--out", out, "--quiet", "--replicates", "2")
    assert code == 0, err
    assert json.loads((out / "manifest.json").read_text())["case_count"] == 4


def test_unknown_chain_in_the_floes_table_is_refused(tmp_path, capsys):
    """A floes table naming a chain the chains table lacks is refused, not ignored."""
    chains = tmp_path / "chains.csv"
    chains.write_text("chain,floe_count,boundary,duration\nc1,2,open,0.1\n")
    floes = tmp_path / "floes.csv"
    floes.write_text("chain,position\nc1,0.0\nc1,0.5\nc2,0.0\n")
    code, _, err = run(capsys, "chain", chains, "--floes", floes, "--out", tmp_path / "out")
    assert code == 2 and "chain(s) ['c2'] that are not in the chains table" in err


def _interrupt(args, tmp_path, wait_for, settle=0.3):
    """Start `floewarp ARGS` in a subprocess, wait until ``wait_for(stderr so far)`` holds and then
    ``settle`` seconds, send SIGINT; returns (exit code, stderr)."""
    environment = {**os.environ, "PYTHONUNBUFFERED": "1"}
    log = tmp_path / "stderr.txt"
    with open(log, "wb") as stderr:
        process = subprocess.Popen([sys.executable, "-m", "floewarp.cli", *map(str, args)], cwd=tmp_path,
                                   stdout=subprocess.DEVNULL, stderr=stderr, env=environment)
        deadline = time.time() + 120
        while time.time() < deadline and process.poll() is None and not wait_for(log.read_text(errors="replace")):
            time.sleep(0.05)
        time.sleep(settle)
        assert process.poll() is None, log.read_text(errors="replace")
        process.send_signal(signal.SIGINT)
        process.wait(timeout=120)
    return process.returncode, log.read_text(errors="replace")


def test_a_ctrl_c_in_a_finalizer_is_remembered_quietly(monkeypatch):
    """A Ctrl-C that lands in a finalizer (as one did in a Warp array's __del__ while a sweep ran:
    Python printed "Exception ignored ... KeyboardInterrupt" and the sweep went on to exit 0) sets
    the CLI's interrupt event and prints nothing; outside the CLI's context Python's own SIGINT
    handling is back."""
    from floewarp.cli import _remembered_interrupts

    class Interrupts:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # the handler runs here, inside the finalizer

    reported = []  # what would reach Python's "Exception ignored" report
    monkeypatch.setattr(sys, "unraisablehook", reported.append)
    before = signal.getsignal(signal.SIGINT)
    with _remembered_interrupts() as interrupted:
        Interrupts()
        time.sleep(0.05)
        assert interrupted.is_set()
    assert signal.getsignal(signal.SIGINT) is before and sys.unraisablehook == reported.append
    assert reported == []


def test_ctrl_c_in_a_sweep_prints_how_to_resume(tmp_path):
    """SIGINT mid-sweep: exit 130, no traceback, one line saying how many chunks are saved and the
    exact command that resumes; that command then finishes the sweep."""
    out = tmp_path / "sweep"
    args = ["sweep", "--out", out, "--axis", "a_over_s0=0.3:2.0:16", "--axis", "wavelength_over_D=2:8:4:log",
            "--replicates", "2", "--chunk-cells", "2", "--quiet", "--threads", "1", "--no-figures"]
    manifest = out / "manifest.json"

    def started(_):
        try:
            return len(json.loads(manifest.read_text())["chunks"]) >= 2
        except (OSError, ValueError, KeyError):
            return False

    code, err = _interrupt(args, tmp_path, started)
    assert code == 130 and "Traceback" not in err and "too late" not in err, err
    line = [l for l in err.splitlines() if "interrupted" in l][0]
    assert "Resume with: floewarp sweep" in line and "--resume" in line
    assert main([str(a) for a in args] + ["--resume"]) == 0


@pytest.mark.parametrize("command", ["simulate", "chain"])
def test_ctrl_c_in_simulate_and_chain_is_one_line(tmp_path, command):
    """SIGINT during a long simulate or chain run ends it with exit 130 and one line, no traceback."""
    if command == "simulate":
        path = tmp_path / "cases.csv"
        pd.DataFrame({"frequency": np.linspace(0.5, 1.5, 4000), "duration": 600.0}).to_csv(path, index=False)
        args = ["simulate", path, "--out", tmp_path / "out", "--quiet"]
    else:
        path = tmp_path / "chains.csv"
        pd.DataFrame({"chain": ["a"], "floe_count": [2000], "duration": [300.0]}).to_csv(path, index=False)
        args = ["chain", path, "--out", tmp_path / "out", "--quiet"]
    # Interrupted a second into the run (it names its device once the checks are done).
    code, err = _interrupt(args, tmp_path, lambda err: "running on" in err, settle=1.0)
    assert code == 130 and "Traceback" not in err, err
    assert f"floewarp {command}: interrupted" in err


def test_command_line_and_python_share_their_defaults():
    """Every flag that sets an option of the API defaults to the API's own default, for simulate
    (SimulateOptions), chain (simulate_chains), attenuate (attenuate) and calibrate
    (run_calibration), and `attenuate --floes`
    (the per-floe table of `chain`) is refused with the flag that gives the count."""
    parser = build_parser()
    simulate = parser.parse_args(["simulate", "cases.csv"])
    defaults = floewarp.SimulateOptions()
    for name in ("method", "rtol", "atol", "dt", "event_capacity", "precision"):
        assert getattr(simulate, name) == getattr(defaults, name), name
    for command, function, names in (
            (["chain"], floewarp.simulate_chains, ("dt", "contact_rounds", "event_capacity")),
            (["attenuate"], floewarp.attenuate, ("periods", "average_periods", "floes_per_bin", "replicates", "tolerance",
                                                 "max_iterations"))):
        args = parser.parse_args(command)
        signature = inspect.signature(function).parameters
        for name in names:
            assert getattr(args, name) == signature[name].default, (command, name)
    calibrate = parser.parse_args(["calibrate"])
    assert calibrate.forcing == inspect.signature(floewarp.calibration.run_calibration).parameters["forcing"].default
    # Without --own-wave the command shares the wave, as run_calibration does by default.
    assert not calibrate.own_wave
    assert inspect.signature(floewarp.calibration.run_calibration).parameters["wave"].default == "shared"
    with pytest.raises(SystemExit) as stopped:
        parser.parse_args(["attenuate", "--floes", "45"])
    assert stopped.value.code == 2


HEAVY = ("pandas", "warp", "scipy", "matplotlib", "xarray", "pyarrow", "floewarp.engine", "floewarp.experiments")


@pytest.mark.parametrize("argv", [["--help"], ["sweep", "--help"], ["analyze", "--help"], ["chain", "--help"],
                                  ["attenuate", "--help"], ["calibrate", "--help"], ["simulate", "--help"]])
def test_help_imports_nothing_heavy(argv):
    """`floewarp --help` and each subcommand's --help answer without importing pandas, Warp, scipy,
    matplotlib, xarray, pyarrow or the engine (what made --help take 3 s): the parser needs only
    floewarp.options and floewarp.detection. Checked in a fresh interpreter by the modules it
    loaded, not by a timing."""
    code = ("import sys\nfrom floewarp.cli import main\ntry:\n    main(%r)\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in sys.modules if m.split('.')[0] in %r or m in %r))" % (argv, HEAVY, HEAVY))
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.strip().splitlines()[-1] == "[]", completed.stdout[-500:]
