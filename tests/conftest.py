"""Shared fixtures. Warp compiles the two-disk kernel once per machine and caches it
(~/.cache/warp); every test below reuses the same compiled module."""

import contextlib
import importlib
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import warp as wp

import floewarp
from floewarp.paper import paper_cases

try:
    import fcntl
except ImportError:  # not POSIX: each worker compiles what it needs, as without xdist
    fcntl = None

#: The package's two kernel modules (a cold CPU build: two-disk 23 s, chain 21 s on 2 cores).
KERNEL_MODULES = ("floewarp.kernels.two_disk", "floewarp.kernels.chain")


@contextlib.contextmanager
def _cache_lock(name):
    """An exclusive lock, shared by the xdist workers, on one module's build in Warp's cache."""
    path = Path(wp.config.kernel_cache_dir) / f"floewarp-tests-{name}.lock"
    with open(path, "w") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


@pytest.fixture(scope="session", autouse=True)
def kernels_built_once():
    """Under xdist, each kernel module is built by one worker while the other builds the other
    (each takes them in its own order, under a lock per module) and then loaded from the cache,
    instead of both workers building both on a cold cache (the suite's first 45 s on 2 cores).
    Without xdist the modules build on first use, as for any user."""
    worker = os.environ.get("PYTEST_XDIST_WORKER")
    if fcntl is None or worker is None or int(os.environ.get("PYTEST_XDIST_WORKER_COUNT", "1")) < 2:
        return
    wp.init()
    order = list(KERNEL_MODULES)
    if int(worker.removeprefix("gw") or 0) % 2:
        order.reverse()
    for name in order:
        with _cache_lock(name):
            wp.load_module(importlib.import_module(name), device="cpu")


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
