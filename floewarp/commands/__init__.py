"""The subcommands of ``floewarp`` (``floewarp.cli``), one module each, named as the subcommand.

``floewarp.cli`` declares every flag without importing any of them, so that ``floewarp --help``
and ``floewarp SUBCOMMAND --help`` answer at once; it imports a subcommand's module only to run
it, and calls its ``run(args)``. Each module imports, at its top, the part of the API it is a
thin layer over. This package's own file holds what every subcommand says to the user with: the
one-line error and the exit codes; ``reporting`` holds what they share that needs the API.
"""

from __future__ import annotations

import sys

EXIT_BAD_INPUT = 2
EXIT_INTERRUPTED = 130


class CommandError(Exception):
    """A bad input to a command: printed as one line, exit code 2."""


def say(line: str):
    """A line for the user on stderr (progress, warnings, errors), flushed at once."""
    print(line, file=sys.stderr, flush=True)
