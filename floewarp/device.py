"""Warp start-up and device names: one place that imports and initialises warp."""

from __future__ import annotations

import contextlib
import ctypes
import functools
import os
import sys
import threading

import warp as wp


def _cuda_driver_present() -> bool:
    """Whether the NVIDIA driver library can be loaded (what Warp looks for at start-up)."""
    if sys.platform == "darwin":
        return False
    names = ("nvcuda.dll",) if os.name == "nt" else ("libcuda.so.1", "libcuda.so")
    for name in names:
        try:
            ctypes.CDLL(name)
            return True
        except OSError:
            continue
    return False


@contextlib.contextmanager
def _quiet_stderr():
    """Silence what native code writes to the process's stderr (file descriptor 2) meanwhile."""
    try:
        saved = os.dup(2)
    except OSError:  # no usable descriptor 2 (embedded interpreters): nothing to silence
        yield
        return
    try:
        with open(os.devnull, "w") as null:
            sys.stderr.flush()
            os.dup2(null.fileno(), 2)
            yield
    finally:
        os.dup2(saved, 2)
        os.close(saved)


@functools.lru_cache(maxsize=1)
def warp():
    """Import and initialise warp once, quietly; returns the ``warp`` module.

    On a machine without an NVIDIA driver, Warp's start-up warning that it could not load the
    CUDA driver is silenced: the CPU is the device there, which ``describe_device`` says."""
    wp.config.log_level = wp.LOG_WARNING  # no start-up banner or module-load lines
    if _cuda_driver_present():
        wp.init()
    else:
        with _quiet_stderr():
            wp.init()
    return wp


# Serialises floewarp's kernel-module loads (``load_kernels``) across threads.
_MODULE_LOADING = threading.Lock()


def load_kernels(module, device) -> None:
    """Load the Warp kernel module ``module`` (a Python module of ``floewarp.kernels``) on
    ``device``, from Warp's kernel cache or compiled, before any of its kernels is launched.

    Warp loads a module at its first launch without a lock. Two threads that each make their
    module's first launch (the shards of ``simulate`` or the chain groups of ``simulate_chains``
    on a multi-core CPU, or two calls in a Dask worker's threads) can each load it; the second
    load replaces the first, whose code is freed while the first thread's kernel runs in it, and
    the process dies of a segmentation fault (``studies/chain_benchmark.py --forcing-ratio
    --quick`` on 2 cores: 11 of 15 fresh processes, Warp 1.20.1). Under this lock one thread
    loads the module and the others find it loaded."""
    with _MODULE_LOADING:
        warp().load_module(module, device=device)


def available_devices() -> list[str]:
    """Names of the devices this machine offers to Warp, e.g. ['cpu', 'cuda:0']."""
    return [str(d) for d in warp().get_devices()]


def default_device() -> str:
    """'cuda' where Warp sees a GPU, else 'cpu': the device to ask for in portable scripts."""
    return "cuda" if any(name.startswith("cuda") for name in available_devices()) else "cpu"


def describe_device(device: str, threads: int | None = None) -> str:
    """One line naming the device a run uses, e.g. 'cpu (2 threads)' or 'cuda:0 (NVIDIA H100 80GB HBM3)'."""
    resolved = resolve_device(device)
    if resolved.is_cpu:
        return f"cpu ({threads or os.cpu_count() or 1} threads)"
    return f"{resolved} ({resolved.name})"


def resolve_device(device: str):
    """Warp device for ``device`` ("cpu", "cuda", "cuda:N"); ValueError naming the devices there are."""
    warp()
    names = available_devices()
    if not isinstance(device, str):
        raise ValueError(f"device must be a string such as 'cpu' or 'cuda:0', got {device!r}")
    if device == "cuda" and not any(name.startswith("cuda") for name in names):
        raise ValueError(f"device 'cuda' is not available here; available devices: {names}")
    if device != "cuda" and device not in names:
        raise ValueError(f"unknown device {device!r}; available devices: {names}")
    return wp.get_device(device)
