"""The ``status`` column of every table floewarp writes: what its words mean, which of them mark a
row whose numbers are not to be used, and the tests for them.

A status is ``"ok"`` or words joined by ``"|"`` (``"max_steps|event_overflow"``). Rows of a
failed status hold NaN in place of their numbers (floewarp never returns numbers from a run that
went non-finite or stopped early); the other words are warnings about rows whose numbers stand.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

#: Every status word, and what it says about its row.
STATUS_WORDS = {
    "nonfinite": "the state went non-finite: the row's numbers are NaN",
    "max_steps": "the case ran out of integrator steps (max_steps): its numbers are NaN",
    "step_underflow": "the adaptive step fell below round-off: its numbers are NaN",
    "event_overflow": "more collisions than event_capacity: the statistics are exact, the event table holds the first ones",
    "resting_contact": "the disks pressed against each other (steps of resting contact, not counted as collisions)",
    "unresolved_contacts": "contact pairs a chain's cluster solve could not settle",
    "unconverged": "the coupled attenuation solve stopped at max_iterations",
    "energy_unclosed": "the attenuation's flux drop and dissipation differ by more than CLOSURE_LIMIT",
}
#: Words after which a row's numbers are NaN.
FAILED_WORDS = frozenset({"nonfinite", "max_steps", "step_underflow", "raft_overrun"})


def join_words(words) -> str:
    """The status of a row from its words: "ok" without any."""
    words = list(words)
    return "|".join(words) if words else "ok"


def words_of(status: str) -> set[str]:
    """The words of one status ("ok" has none)."""
    return set() if status == "ok" else set(str(status).split("|"))


def failed(status) -> np.ndarray:
    """True where a status (one string, or a column of them) holds a word of FAILED_WORDS."""
    values = pd.Series(status if not isinstance(status, str) else [status], dtype=object)
    return np.array([bool(words_of(value) & FAILED_WORDS) for value in values], dtype=bool)
