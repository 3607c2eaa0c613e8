"""Every fenced Python block of README.md and of the user's guide in docs/ runs as written, in a
fresh folder, in its own process."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: Pages whose Python blocks run: the landing page and the user's guide (the other pages show
#: the studies' commands, which the studies' own quick modes exercise).
PAGES = ("README.md",) + tuple(f"docs/{page}" for page in (
    "getting-started.md", "python.md", "sweeps.md", "chains.md", "experiments.md", "calibration.md", "forcing.md",
    "rafting.md"))
BLOCKS = [(page, block) for page in PAGES
          for block in re.findall(r"```python\n(.*?)```", (ROOT / page).read_text(), flags=re.S)]


def test_readme_and_guide_have_python_blocks():
    """The README shows floewarp from Python, and so does the guide (so the test below has
    something to run)."""
    pages = [page for page, _ in BLOCKS]
    assert pages.count("README.md") >= 1 and len(BLOCKS) >= 8


@pytest.mark.parametrize("index", range(len(BLOCKS)), ids=[f"{page}-{i}" for i, (page, _) in enumerate(BLOCKS)])
def test_python_block_runs_as_written(index, tmp_path):
    """Block ``index`` runs without error from an empty folder, with nothing but floewarp installed
    (no GPU, no data files: the experiments block uses the shipped example campaign), and prints
    no warning about a missing CUDA driver."""
    page, block = BLOCKS[index]
    environment = {**os.environ, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "default"}
    completed = subprocess.run([sys.executable, "-c", block], cwd=tmp_path, capture_output=True, text=True,
                               timeout=300, env=environment)
    assert completed.returncode == 0, f"{page}:\n{block}\n--- stderr ---\n{completed.stderr[-3000:]}"
    assert "Could not find or load the NVIDIA CUDA driver" not in completed.stderr
