"""What the subcommands share that needs the API: the device they run on, the output folder they
check before computing, and the errors each answers with one line and exit code 2."""

from __future__ import annotations

from pathlib import Path

from ..device import describe_device
from ..measurement_files import MeasurementFileError
from ..tables import TableWriteError, check_writable
from . import CommandError, say

#: The errors a subcommand answers with one line naming the bad input, and exit code 2.
BAD_INPUT = (CommandError, MeasurementFileError, TableWriteError, ValueError)


def running_on(device: str, threads=None):
    """Say which device (and how many CPU threads) the command runs on."""
    say(f"floewarp: running on {describe_device(device, threads)}")


def prepare_out(out) -> Path:
    """The output folder, made and checked writable before anything is computed (TableWriteError)."""
    return check_writable(out)
