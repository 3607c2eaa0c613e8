"""Ordinary mistakes a new user makes, tried through the command line, and what floewarp answers.

Each row is a bad input (a file or an option), the command run on it, its exit code and the
first line floewarp prints on stderr (or, for inputs that are read correctly after all, the line
of stdout that shows how they were read). Nothing here is asserted; tests/test_cli.py,
tests/test_inputs.py and tests/test_measurement_files.py hold the assertions. This is the record
a person reads.

    python studies/bad_inputs.py          # about a minute (every row starts Python and Warp)
"""

from __future__ import annotations

import subprocess
import sys
import tempfile
from pathlib import Path

from floewarp import experiments


def files(folder: Path) -> dict[str, Path]:
    """The bad files, written into ``folder``."""
    sheet = experiments.example_campaign(folder / "campaign")
    campaign = sheet.parent
    tracks = campaign / "run01.tsv"
    data = tracks.read_bytes()
    (campaign / "cut.tsv").write_bytes(data[:3000])
    (campaign / "header_only.tsv").write_bytes(data[: data.index(b"\n", data.index(b"Frame")) + 1])
    for name, tsv in (("cut_sheet.csv", "cut.tsv"), ("header_only_sheet.csv", "header_only.tsv")):
        (campaign / name).write_text(f"run,tracks,frequency,amplitude,s0\nrun01,{tsv},1.0,0.0172,0.02\n")
    written = {
        "no_label.csv": "frequency,amplitude,duration\n1.2,0.02,20\n0.8,0.02,20\n",
        "semicolon.csv": "label;frequency;amplitude;duration\nx;1.2;0.02;20\n",
        "tab.csv": "label\tfrequency\tamplitude\tduration\nx\t1.2\t0.02\t20\n",
        "pipe.csv": "label|frequency|amplitude\nx|1.2|0.02\n",
        "empty.csv": "",
        "header_only.csv": "frequency,amplitude\n",
        "nan.csv": "label,frequency,amplitude\nx,1.0,\ny,1.2,0.02\n",
        "negative_gap.csv": "label,frequency,amplitude,s0\nx,1.0,0.02,-0.01\n",
        "unknown_column.csv": "label,frequency,amplitde\nx,1.0,0.02\n",
        "both_wave.csv": "label,frequency,wavelength\nx,1.0,1.5\n",
        "text_value.csv": "label,frequency,amplitude\nx,one,0.02\n",
        "too_long.csv": "label,frequency,duration\nx,1.0,1e7\n",
        "bad_sweep.toml": "[sweep]\nreplicates = 2.5\n[axes]\namplitud = {start = 0.01, stop = 0.02, num = 2}\n",
    }
    out = {name: folder / name for name in written}
    for name, text in written.items():
        out[name].write_text(text)
    out.update(campaign=sheet, cut_tracks=campaign / "cut_sheet.csv", header_only=campaign / "header_only_sheet.csv")
    return out


def main():
    print("reproduce: python studies/bad_inputs.py")
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        f = files(folder)
        out = folder / "out"
        rows = [
            ("cases CSV without a label column", ["simulate", str(f["no_label.csv"]), "--out", str(out / "a")]),
            ("semicolon-separated cases CSV", ["simulate", str(f["semicolon.csv"]), "--out", str(out / "b")]),
            ("tab-separated cases CSV", ["simulate", str(f["tab.csv"]), "--out", str(out / "c")]),
            ("pipe-separated cases CSV (one column with separators)", ["simulate", str(f["pipe.csv"]), "--out", str(out / "d")]),
            ("empty cases file", ["simulate", str(f["empty.csv"]), "--out", str(out / "e")]),
            ("cases file with a header and no rows", ["simulate", str(f["header_only.csv"]), "--out", str(out / "f")]),
            ("a missing value", ["simulate", str(f["nan.csv"]), "--out", str(out / "g")]),
            ("negative initial gap s0", ["simulate", str(f["negative_gap.csv"]), "--out", str(out / "h")]),
            ("misspelt column", ["simulate", str(f["unknown_column.csv"]), "--out", str(out / "i")]),
            ("frequency and wavelength both", ["simulate", str(f["both_wave.csv"]), "--out", str(out / "j")]),
            ("text in a numeric column", ["simulate", str(f["text_value.csv"]), "--out", str(out / "k")]),
            ("record too long for the step budget", ["simulate", str(f["too_long.csv"]), "--out", str(out / "l")]),
            ("cases file that does not exist", ["simulate", str(folder / "nope.csv"), "--out", str(out / "m")]),
            ("output folder that cannot be written", ["simulate", str(f["no_label.csv"]), "--out", "/proc/floewarp"]),
            ("analyze --eps -1", ["analyze", str(f["campaign"]), "--eps", "-1", "--out", str(out / "n")]),
            ("analyze --noise -0.01", ["analyze", str(f["campaign"]), "--noise", "-0.01", "--out", str(out / "o")]),
            ("analyze a QTM export cut at 3 kB", ["analyze", str(f["cut_tracks"]), "--out", str(out / "p")]),
            ("analyze a QTM export with its header only", ["analyze", str(f["header_only"]), "--out", str(out / "q")]),
            ("sweep TOML with a typo and a fractional count", ["sweep", "--config", str(f["bad_sweep.toml"]), "--out", str(out / "r")]),
            ("sweep --uncertain posterior with a range as well", ["sweep", "--uncertain", "posterior", "--uncertain", "K=0.3:0.4", "--out", str(out / "s")]),
            ("chain --dt 0", ["chain", "--dt", "0", "--out", str(out / "t")]),
            ("simulate --device cuda:7 on a machine without it", ["simulate", str(f["no_label.csv"]), "--device", "cuda:7", "--out", str(out / "u")]),
            ("attenuate --concentration 1.2", ["attenuate", "--concentration", "1.2", "--out", str(out / "v")]),
            ("calibrate --population 2", ["calibrate", "--population", "2", "--out", str(out / "w")]),
        ]
        width = max(len(r[0]) for r in rows)
        for what, args in rows:
            run = subprocess.run([sys.executable, "-m", "floewarp.cli", *args], capture_output=True, text=True, timeout=300)
            lines = [line for line in run.stderr.splitlines() if line.strip() and "Warp" not in line]
            said = lines[-1] if lines else next((line for line in run.stdout.splitlines() if line.strip()), "")
            print(f"{what:<{width}}  exit {run.returncode:>3}  {said.replace(str(folder), '…')[:220]}", flush=True)


if __name__ == "__main__":
    main()
