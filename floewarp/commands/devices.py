"""``floewarp devices``: the devices Warp sees, and the default one."""

from __future__ import annotations

from ..device import available_devices, default_device
from . import say


def run(args) -> int:
    print("\n".join(available_devices()))
    say(f"default device: {default_device()}")
    return 0
