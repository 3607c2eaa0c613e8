"""Shared fixtures. Warp compiles the two-disk kernel once per machine and caches it
(~/.cache/warp); every test below reuses the same compiled module."""

import numpy as np
import pandas as pd
import pytest

import floewarp
from floewarp.paper import paper_cases


@pytest.fixture(scope="session")
def paper_result():
    """The 22 paper conditions with the default catalogue, run once per session."""
    return floewarp.simulate(paper_cases())


@pytest.fixture(scope="session")
def random_cases():
    """24 seeded random cases: f 0.5–1.5 Hz, a/s0 0.25–3, c_d 0–0.1, random envelope and
    phase, every second one with the extended forces of Eq. 15; 30 s records."""
    rng = np.random.default_rng(20171127)
    n = 24
    extended = np.arange(n) % 2 == 1
    return pd.DataFrame({
        "frequency": rng.uniform(0.5, 1.5, n),
        "amplitude": rng.uniform(0.25, 3.0, n) * 0.02,
        "c_d": rng.uniform(0.0, 0.1, n),
        "t_s": rng.uniform(1.0, 10.0, n),
        "beta": rng.uniform(1.0, 3.0, n),
        "phase": rng.uniform(0.0, 2 * np.pi, n),
        "M_d": np.where(extended, rng.uniform(0.0, 0.08, n), 0.0),
        "M_s": np.where(extended, rng.uniform(0.0, 0.03, n), 0.0),
        "duration": 30.0,
    }, index=[f"random{i}" for i in range(n)])
