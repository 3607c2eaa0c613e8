"""What the two-disk benchmarks share: the tolerances they run floewarp at, and the tiled paper
cases they all time (studies/benchmark.py, numba_two_disk.py, host_profile.py, gpu_session.py,
register_budget.py import it; it imports nothing of theirs)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from floewarp.options import SimulateOptions
from floewarp.paper import paper_cases

#: floewarp's default tolerances and step cap (SimulateOptions), named so that a benchmark states
#: what it timed and the alternatives are held to the same.
DEFAULTS = SimulateOptions()
RTOL, ATOL, MAX_STEP_PERIODS = DEFAULTS.rtol, DEFAULTS.atol, DEFAULTS.max_step_periods


def tiled_paper_cases(count: int, seed: int = 0) -> pd.DataFrame:
    """``count`` cases cycling through the 22 paper conditions, each with a random wave phase
    (so the tiles are distinct experiments of the same cost)."""
    base = paper_cases().reset_index()
    cases = base.iloc[np.arange(count) % len(base)].reset_index(drop=True)
    cases["phase"] = np.random.default_rng(seed).uniform(0, 2 * np.pi, count)
    return cases.drop(columns=["label"])
