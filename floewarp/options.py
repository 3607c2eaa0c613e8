"""The options of a two-disk run: one frozen record, used by ``simulate``, ``check_simulation``,
a sweep's ``[simulate]`` table and the command line, so that their defaults cannot drift apart.

    options = floewarp.SimulateOptions(rtol=1e-9)             # checked when made
    floewarp.simulate(cases, options=options)                  # or simulate(cases, rtol=1e-9)
    floewarp.SimulateOptions().replace(method="rk4", dt=5e-4)  # a changed copy, checked again

Where a run happens and what it hands back (device, threads, progress bar, which trajectories)
are not options of the physics or the numerics and stay arguments of ``simulate``.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

#: Integrators of the two-disk kernel, by name, and the number the kernel knows each by.
METHODS = {"dopri5": 0, "rk4": 1}

#: Working precisions of the two-disk kernel: float64 (the default, the paper's accuracy) or float32
#: (opt in: half the registers and memory traffic on a GPU; time and the wave's phase stay float64).
PRECISIONS = ("float64", "float32")

#: The tightest tolerances float32 can hold: its round-off (about 6e-8 of a value) must stay well
#: below what the error control asks for, or the steps shrink to nothing. Also the tolerances
#: ``SimulateOptions.float32()`` sets.
FLOAT32_TOLERANCES = {"rtol": 1e-6, "atol": 1e-8}


@dataclass(frozen=True)
class OptionRange:
    """Allowed values of a numeric option: (low, high], or [low, high] with ``low_open=False``;
    ``integer`` options must be whole numbers."""

    low: float
    high: float
    unit: str
    low_open: bool = True
    integer: bool = False

    def check(self, name: str, value) -> None:
        """ValueError naming the option, its value and the allowed range, for a value outside it."""
        if self.integer:
            if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not self.low <= value <= self.high:
                raise ValueError(f"option '{name}' = {value!r} must be an integer in [{self.low:.0f}, {self.high:.0f}]")
            return
        number = isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)
        inside = number and math.isfinite(value) and (value > self.low if self.low_open else value >= self.low) \
            and value <= self.high
        if not inside:
            left = "(" if self.low_open else "["
            raise ValueError(f"option '{name}' = {value!r} out of range; allowed {left}{self.low:g}, {self.high:g}] "
                             f"{self.unit}".rstrip())


#: The surge models of a case: the paper's slope sliding (Eq. 5), linear potential flow of a lone
#: disk, or of the pair (each disk sheltered by and radiating to the other: floewarp.pair_hydrodynamics).
FORCINGS = ("slope", "potential", "pair")
#: The forcings the calibration can fit (under the pair forcing its drift and scattering are the table's, not free).
CALIBRATION_FORCINGS = ("slope", "potential", "pair")
#: The surge models of a chain's floes ('pair': each floe's interaction with its two neighbours, regular seas).
CHAIN_FORCINGS = ("slope", "potential", "pair")

#: The allowed values of each numeric option of ``SimulateOptions``.
SIMULATE_RANGES = {
    "rtol": OptionRange(1e-14, 1e-2, ""),
    "atol": OptionRange(0.0, 1e-2, "m or m/s"),
    "dt": OptionRange(0.0, 10.0, "s"),
    "max_step_periods": OptionRange(0.0, 0.25, "wave periods"),
    "max_steps": OptionRange(1, 2**31 - 1, "steps", integer=True),
    "event_capacity": OptionRange(0, 1_000_000, "rows", low_open=False, integer=True),
    "resting_speed": OptionRange(0.0, 1.0, "m/s", low_open=False),
    "steady_window": OptionRange(0.0, math.inf, "s"),
    "sample_rate": OptionRange(0.0, 1e6, "Hz"),
    "tracking_rate": OptionRange(0.0, 1e5, "Hz", low_open=False),
}


@dataclass(frozen=True)
class SimulateOptions:
    """How ``simulate`` integrates each two-disk case and what it records of it.

    method: "dopri5" (adaptive Dormand–Prince 5(4), as the paper's MATLAB ode45) or "rk4"
    (fixed step ``dt``).
    rtol [-], atol [m and m/s]: error tolerances of "dopri5".
    dt [s]: the fixed step of "rk4" (at most a quarter of the shortest wave period).
    max_step_periods [wave periods]: largest step, as a fraction of each case's wave period
    (≤ 1/4); it also bounds how far apart the contact test samples lie.
    max_steps [-]: step budget per case; a case that exhausts it is flagged ``max_steps``.
    event_capacity [rows per case]: event-table rows kept per case; collisions past it are counted
    in ``events_dropped`` and flagged ``event_overflow`` (the summary statistics stay exact); 0
    keeps no event table at all (sweeps), with nothing flagged.
    resting_speed [m/s]: contacts slower than this are resting contacts, not collisions (1 µm/s:
    far below the weakest collision the paper reports, 12 mm/s).
    steady_window [s]: length of the steady window at the end of the record (whole wave periods)
    over which separation, drift and surge are measured (the paper's 30 s, Sec. II B).
    sample_rate [Hz]: rate of the sampled trajectories (200 Hz, the paper's tracking rate).
    tracking_rate [Hz]: rate of the simulated tracker that measures V_col as the experiments do
    (``v_col_tracked_*``: 10-sample fits before the contact, Sec. II C); 0 turns it off.
    precision: "float64" (default) or "float32", the kernel's working precision for positions,
    velocities, forces and the integrator's stages; time and the wave's phase are float64 in both.
    float32 needs rtol ≥ 1e-6 and atol ≥ 1e-8 (``FLOAT32_TOLERANCES``; ``SimulateOptions.float32()``
    sets them) and agrees with float64 in distribution, not case by case (docs/speed.md, "float32").

    Every value is checked when the record is made: ValueError names the option and its range.
    """

    method: str = "dopri5"
    rtol: float = 1e-8
    atol: float = 1e-10
    dt: float = 1e-3
    max_step_periods: float = 1.0 / 16.0
    max_steps: int = 5_000_000
    event_capacity: int = 256
    resting_speed: float = 1e-6
    steady_window: float = 30.0
    sample_rate: float = 200.0
    tracking_rate: float = 200.0
    precision: str = "float64"

    def __post_init__(self):
        if self.method not in METHODS:
            raise ValueError(f"option 'method' = {self.method!r} unknown; allowed {sorted(METHODS)}")
        if self.precision not in PRECISIONS:
            raise ValueError(f"option 'precision' = {self.precision!r} unknown; allowed {list(PRECISIONS)}")
        for name, allowed in SIMULATE_RANGES.items():
            allowed.check(name, getattr(self, name))
        if self.precision == "float32":
            for name, smallest in FLOAT32_TOLERANCES.items():
                if getattr(self, name) < smallest:
                    raise ValueError(f"option '{name}' = {getattr(self, name)!r} is below what precision='float32' "
                                     f"resolves; allowed [{smallest:g}, {SIMULATE_RANGES[name].high:g}] with float32 "
                                     f"(SimulateOptions.float32() sets rtol={FLOAT32_TOLERANCES['rtol']:g}, "
                                     f"atol={FLOAT32_TOLERANCES['atol']:g})")

    @classmethod
    def float32(cls, **changes) -> SimulateOptions:
        """The defaults in float32 with the tightest tolerances it holds (``FLOAT32_TOLERANCES``),
        and ``changes``: ``simulate(cases, options=SimulateOptions.float32())``."""
        return cls.from_mapping({"precision": "float32", **FLOAT32_TOLERANCES, **changes})

    @classmethod
    def names(cls) -> tuple[str, ...]:
        """The option names, in order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_mapping(cls, mapping: dict, base: SimulateOptions | None = None) -> SimulateOptions:
        """``base`` (default: the defaults) with the options of ``mapping`` changed; ValueError naming
        any key that is not an option, with the allowed ones."""
        unknown = sorted(set(mapping) - set(cls.names()))
        if unknown:
            raise ValueError(f"unknown option(s) {unknown} of simulate; allowed: {sorted(cls.names())}")
        return dataclasses.replace(base or cls(), **mapping)

    def replace(self, **changes) -> SimulateOptions:
        """A copy with ``changes`` (checked as a new record is)."""
        return SimulateOptions.from_mapping(changes, self)

    @property
    def method_code(self) -> int:
        """The integrator's number in the kernel (``METHODS``)."""
        return METHODS[self.method]
