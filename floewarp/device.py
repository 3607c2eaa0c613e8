"""Warp start-up and device names: one place that imports and initialises warp."""

from __future__ import annotations

import functools


@functools.lru_cache(maxsize=1)
def warp():
    """Import and initialise warp once, quietly; returns the ``warp`` module."""
    import warp as wp

    wp.config.log_level = wp.LOG_WARNING  # no start-up banner or module-load lines
    wp.init()
    return wp


def available_devices() -> list[str]:
    """Names of the devices this machine offers to Warp, e.g. ['cpu', 'cuda:0']."""
    return [str(d) for d in warp().get_devices()]


def resolve_device(device: str):
    """Warp device for ``device`` ("cpu", "cuda", "cuda:N"); ValueError naming the devices there are."""
    wp = warp()
    names = available_devices()
    if not isinstance(device, str):
        raise ValueError(f"device must be a string such as 'cpu' or 'cuda:0', got {device!r}")
    if device == "cuda" and not any(name.startswith("cuda") for name in names):
        raise ValueError(f"device 'cuda' is not available here; available devices: {names}")
    if device != "cuda" and device not in names:
        raise ValueError(f"unknown device {device!r}; available devices: {names}")
    return wp.get_device(device)
