"""Every fenced Python block of README.md runs as written, in a fresh folder, in its own process."""

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[1] / "README.md"
BLOCKS = re.findall(r"```python\n(.*?)```", README.read_text(), flags=re.S)


def test_readme_has_python_blocks():
    """The README shows floewarp from Python (so the test below has something to run)."""
    assert len(BLOCKS) >= 3


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_python_block_runs_as_written(index, tmp_path):
    """README block ``index`` runs without error from an empty folder, with nothing but floewarp
    installed (no GPU, no data files: the experiments block uses the shipped example campaign),
    and prints no warning about a missing CUDA driver."""
    environment = {**os.environ, "MPLBACKEND": "Agg", "PYTHONWARNINGS": "default"}
    completed = subprocess.run([sys.executable, "-c", BLOCKS[index]], cwd=tmp_path, capture_output=True, text=True,
                               timeout=300, env=environment)
    assert completed.returncode == 0, f"block {index}:\n{BLOCKS[index]}\n--- stderr ---\n{completed.stderr[-3000:]}"
    assert "Could not find or load the NVIDIA CUDA driver" not in completed.stderr
