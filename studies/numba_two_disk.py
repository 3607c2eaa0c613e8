"""The two-disk model as a CPU user would write it without floewarp: numba, ``prange`` over cases,
fixed-step RK4.

This is the alternative that ``studies/benchmark.py`` sets beside floewarp on the CPU. It is written
from the paper's equations (Yiew et al. 2017) and shares no code with floewarp:
- Eq. 14 (Eq. 5 with the Eq. 15 drift and scattering forces) for each disk, under the wave of
  Eq. 6 with the transient envelope of Sec. III A and the surface velocity of Eq. 7b;
- the pitch-corrected edges of Eqs. 9-10 for the gap;
- the restitution law of Eq. 12 at each contact.

The step is fixed (``steps_per_period`` RK4 steps per wave period, default 128). A step whose end
has the disks overlapping while approaching is located by bisection on the step length, redoing
the RK4 step from its start each time (40 halvings), and the restitution law is applied there;
the integration then carries on from the contact. That is the usual hand-written event handling;
it costs 40 extra steps per collision, which matters little because collisions are rare next to
steps. Returns per case: the collision count, the mean V_col = ½|V1 − V2| at contact (Eq. 13),
and the steps taken.

    python studies/numba_two_disk.py            # 22 paper cases: numba against floewarp, agreement and speed
    python studies/numba_two_disk.py --accuracy # work and precision: numba at 16-128 steps/period and floewarp at
                                                # rtol 1e-4 to 1e-8 and step caps T/16 to T/4 on 10^4 tiled cases; their speed ratio at
                                                # equal accuracy (--quick: 2 200 cases, one run each)
"""

from __future__ import annotations

import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

import floewarp
from floewarp.paper import paper_cases

sys.path.insert(0, str(Path(__file__).resolve().parent))  # benchmark_cases, also under PYTHONSAFEPATH
from benchmark_cases import ATOL, MAX_STEP_PERIODS, RTOL, tiled_paper_cases  # noqa: E402

try:
    import numba
    from numba import njit, prange
except ImportError:  # pragma: no cover - the benchmark says how to install it
    numba = None

# Columns of the completed cases table (floewarp.validate_cases), in the order the kernel reads them.
FIELDS = ("omega", "wavenumber", "coth_kh", "amplitude", "phase", "t_s", "beta", "diameter", "mass", "c_m", "c_d",
          "K", "C", "restitution", "s0", "duration", "M_s", "M_d", "kappa", "t_m", "water_density", "gravity")
BISECTIONS = 40


def wavenumbers(frequency: np.ndarray, depth: np.ndarray, gravity: np.ndarray) -> np.ndarray:
    """k [1/m] of ω² = g k tanh(k h), by Newton's method from the deep-water guess (vectorised)."""
    omega = 2 * np.pi * frequency
    k = omega**2 / gravity
    for _ in range(60):
        t = np.tanh(k * depth)
        f = gravity * k * t - omega**2
        k = k - f / (gravity * (t + k * depth * (1 - t * t)))
    return k


def pack(cases: pd.DataFrame) -> np.ndarray:
    """A completed cases table (every input column, frequency given) as a float64 array (cases, fields)."""
    frame = cases.copy()
    frame["omega"] = 2 * np.pi * frame["frequency"]
    frame["wavenumber"] = wavenumbers(frame["frequency"].to_numpy(), frame["depth"].to_numpy(), frame["gravity"].to_numpy())
    frame["coth_kh"] = 1 / np.tanh(frame["wavenumber"] * frame["depth"])
    return np.ascontiguousarray(frame[list(FIELDS)].to_numpy(dtype=np.float64))


if numba is not None:

    @njit(cache=True, fastmath=False)
    def _envelope(t, p):
        if p[5] <= 0.0 or t >= p[5]:
            return p[3]
        if t <= 0.0:
            return 0.0
        return p[3] * (t / p[5]) ** p[6]

    @njit(cache=True, fastmath=False)
    def _acceleration(t, x, v, rest, sign, p):
        a = _envelope(t, p)
        theta = p[1] * x - p[0] * t + p[4]
        slope = a * p[1] * math.cos(theta)
        relative = p[0] * a * math.sin(theta) * p[2] - v
        area = math.pi * p[7] * p[7] / 4.0
        force = (-p[8] * p[21] * slope + p[20] * p[10] * area * abs(relative) * relative
                 - p[11] * (x - rest) - p[12] * v)
        if p[16] != 0.0 or p[17] != 0.0:
            force += (sign * p[16] + p[17]) / (1.0 + math.exp(-p[18] * (t - p[19])))
        return force / (p[8] * (1.0 + p[9]))

    @njit(cache=True, fastmath=False)
    def _rk4(t, y, h, p, rest1, rest2):
        x1, x2, v1, v2 = y[0], y[1], y[2], y[3]
        k1x1, k1x2 = v1, v2
        k1v1 = _acceleration(t, x1, v1, rest1, -1.0, p)
        k1v2 = _acceleration(t, x2, v2, rest2, 1.0, p)
        th = t + 0.5 * h
        k2x1, k2x2 = v1 + 0.5 * h * k1v1, v2 + 0.5 * h * k1v2
        k2v1 = _acceleration(th, x1 + 0.5 * h * k1x1, k2x1, rest1, -1.0, p)
        k2v2 = _acceleration(th, x2 + 0.5 * h * k1x2, k2x2, rest2, 1.0, p)
        k3x1, k3x2 = v1 + 0.5 * h * k2v1, v2 + 0.5 * h * k2v2
        k3v1 = _acceleration(th, x1 + 0.5 * h * k2x1, k3x1, rest1, -1.0, p)
        k3v2 = _acceleration(th, x2 + 0.5 * h * k2x2, k3x2, rest2, 1.0, p)
        k4x1, k4x2 = v1 + h * k3v1, v2 + h * k3v2
        k4v1 = _acceleration(t + h, x1 + h * k3x1, k4x1, rest1, -1.0, p)
        k4v2 = _acceleration(t + h, x2 + h * k3x2, k4x2, rest2, 1.0, p)
        out = np.empty(4)
        out[0] = x1 + h / 6.0 * (k1x1 + 2.0 * (k2x1 + k3x1) + k4x1)
        out[1] = x2 + h / 6.0 * (k1x2 + 2.0 * (k2x2 + k3x2) + k4x2)
        out[2] = v1 + h / 6.0 * (k1v1 + 2.0 * (k2v1 + k3v1) + k4v1)
        out[3] = v2 + h / 6.0 * (k1v2 + 2.0 * (k2v2 + k3v2) + k4v2)
        return out

    @njit(cache=True, fastmath=False)
    def _gap(t, y, p):
        a = _envelope(t, p)
        s1 = a * p[1] * math.cos(p[1] * y[0] - p[0] * t + p[4])
        s2 = a * p[1] * math.cos(p[1] * y[1] - p[0] * t + p[4])
        return (y[1] - p[7] / (2.0 * math.sqrt(1.0 + s2 * s2))) - (y[0] + p[7] / (2.0 * math.sqrt(1.0 + s1 * s1)))

    @njit(cache=True, fastmath=False)
    def _one_case(p, steps_per_period, out):
        h = 2.0 * math.pi / p[0] / steps_per_period
        rest1, rest2 = 0.0, p[7] + p[14]
        y = np.empty(4)
        y[0], y[1], y[2], y[3] = rest1, rest2, 0.0, 0.0
        t, duration, eps = 0.0, p[15], p[13]
        collisions, v_col_sum, steps = 0, 0.0, 0
        while t < duration - 1e-12:
            step = min(h, duration - t)
            y_new = _rk4(t, y, step, p, rest1, rest2)
            steps += 1
            if _gap(t + step, y_new, p) < 0.0 and y_new[2] > y_new[3]:
                low, high = 0.0, step
                for _ in range(BISECTIONS):
                    mid = 0.5 * (low + high)
                    if _gap(t + mid, _rk4(t, y, mid, p, rest1, rest2), p) < 0.0:
                        high = mid
                    else:
                        low = mid
                y_new = _rk4(t, y, high, p, rest1, rest2)
                steps += BISECTIONS
                v1, v2 = y_new[2], y_new[3]
                collisions += 1
                v_col_sum += 0.5 * abs(v1 - v2)
                y_new[2] = ((1.0 - eps) * v1 + (1.0 + eps) * v2) / 2.0
                y_new[3] = ((1.0 + eps) * v1 + (1.0 - eps) * v2) / 2.0
                step = high
            t += step
            y = y_new
        out[0] = collisions
        out[1] = v_col_sum / collisions if collisions else math.nan
        out[2] = steps

    @njit(parallel=True, cache=True)
    def _all_cases(packed, steps_per_period, out):
        for i in prange(packed.shape[0]):
            _one_case(packed[i], steps_per_period, out[i])


def simulate_numba(cases: pd.DataFrame, steps_per_period: int = 128, threads: int | None = None) -> pd.DataFrame:
    """Run every case of a completed cases table (``floewarp.validate_cases``); returns
    n_collisions, v_col_mean [m/s] and steps per case, index as ``cases``."""
    if numba is None:
        raise ImportError("numba is not installed: pip install numba (or pip install '.[bench]')")
    if threads:
        numba.set_num_threads(threads)
    packed = pack(cases)
    out = np.zeros((len(packed), 3))
    _all_cases(packed, float(steps_per_period), out)
    return pd.DataFrame({"n_collisions": out[:, 0].astype(int), "v_col_mean": out[:, 1], "steps": out[:, 2].astype(int)},
                        index=cases.index)


def compile_numba():
    """Compile (or load from numba's cache) the kernel on two short cases."""
    simulate_numba(floewarp.validate_cases(pd.DataFrame({"frequency": [1.0, 1.0], "duration": [1.0, 1.0]})))


def agreement(table: pd.DataFrame, reference: pd.DataFrame) -> dict:
    """How well ``table`` (n_collisions, v_col_mean per case) matches ``reference`` row by row:
    the fraction of cases with the same collision count, and the median and largest relative
    V_col difference over the cases where both have one."""
    n, v = table["n_collisions"].to_numpy(), table["v_col_mean"].to_numpy(dtype=float)
    n_ref, v_ref = reference["n_collisions"].to_numpy(), reference["v_col_mean"].to_numpy(dtype=float)
    both = np.isfinite(v) & np.isfinite(v_ref)
    error = np.abs(v[both] / v_ref[both] - 1)
    return dict(same_collision_count=float(np.mean(n == n_ref)),
                v_col_error_median=float(np.median(error)) if both.any() else None,
                v_col_error_max=float(np.max(error)) if both.any() else None)


#: floewarp's settings in the work-precision comparison, (rtol, max_step_periods): the default
#: step cap (T/16) at tolerances from 1e-4 to the default 1e-8, and looser caps at loose
#: tolerances. Below rtol 1e-6 the cap, not the tolerance, sets floewarp's steps (16 per period
#: at least, each of six right-hand sides), so a comparison at numba's coarsest accuracy (16 RK4
#: steps per period, about 95 % of the cases with the reference's collision count) needs the looser
#: caps to meet floewarp about as accurate as it, not far more accurate and slower.
ACCURACY_SETTINGS = tuple((rtol, MAX_STEP_PERIODS) for rtol in (1e-4, 3e-5, 1e-5, 3e-6, 1e-6, 3e-7, 1e-7, 3e-8, RTOL)) + (
    (1e-4, 1 / 8), (1e-4, 1 / 4), (1e-5, 1 / 8), (1e-5, 1 / 4), (1e-6, 1 / 8))


def accuracy_table(count: int = 10000, reference_count: int = 2200, steps=(16, 32, 64, 128),
                   settings=ACCURACY_SETTINGS, repeats: int = 2) -> pd.DataFrame:
    """Speed and accuracy of the numba code at several fixed steps, and of floewarp at several
    tolerances and step caps (``settings``: (rtol, max_step_periods); atol = rtol / 100, as the
    default pair 1e-8, 1e-10), against floewarp at rtol = 1e-11 on the first ``reference_count``
    of ``count`` tiled paper cases (studies/benchmark_cases.py): cases/s (best of ``repeats``), the
    fraction of cases with the same collision count, and the median and largest relative V_col
    difference."""
    cases = floewarp.validate_cases(tiled_paper_cases(count))
    tight = floewarp.simulate(cases.iloc[:reference_count], rtol=1e-11, atol=1e-13, max_step_periods=MAX_STEP_PERIODS,
                              event_capacity=0, progress=False).summary
    def best_of(run):
        """(the last run's table, the shortest of ``repeats`` runs' wall times [s])."""
        seconds = []
        for _ in range(repeats):
            started = time.perf_counter()
            table = run()
            seconds.append(time.perf_counter() - started)
        return table, min(seconds)

    rows = []
    for rtol, cap in settings:
        ours, seconds = best_of(lambda rtol=rtol, cap=cap: floewarp.simulate(
            cases, rtol=rtol, atol=rtol * (ATOL / RTOL), max_step_periods=cap, event_capacity=0,
            progress=False).summary)
        label = f"floewarp dopri5, rtol {rtol:g}" + ("" if cap == MAX_STEP_PERIODS else f", step <= T/{1 / cap:g}")
        rows.append(dict(code=label, rtol=rtol, max_step_periods=cap, cases_per_second=count / seconds,
                         **agreement(ours.iloc[:reference_count], tight)))
    compile_numba()
    for steps_per_period in steps:
        table, seconds = best_of(lambda per_period=steps_per_period: simulate_numba(cases, steps_per_period=per_period))
        rows.append(dict(code=f"numba rk4, {steps_per_period} steps/period", rtol=np.nan, max_step_periods=1 / steps_per_period,
                         cases_per_second=count / seconds, **agreement(table.iloc[:reference_count], tight)))
    return pd.DataFrame(rows).set_index("code")


def at_equal_accuracy(table: pd.DataFrame) -> pd.DataFrame:
    """For each numba row of ``accuracy_table``: the fastest floewarp setting at least as accurate
    on both counts (the same collision count on as many cases or more, a median V_col error as
    small or smaller), and floewarp's speed there over numba's. NaN where no floewarp setting of
    the table is that accurate."""
    ours = table[table["rtol"].notna()].sort_values("cases_per_second", ascending=False)
    rows = []
    for code, alt in table[table["rtol"].isna()].iterrows():
        good = ours[(ours["same_collision_count"] >= alt["same_collision_count"])
                    & (ours["v_col_error_median"] <= alt["v_col_error_median"])]
        match = good.iloc[0] if len(good) else None
        rows.append(dict(alternative=code, floewarp=None if match is None else match.name,
                         floewarp_over_alternative=np.nan if match is None
                         else match["cases_per_second"] / alt["cases_per_second"]))
    return pd.DataFrame(rows).set_index("alternative")


def main():
    print(f"reproduce: python studies/numba_two_disk.py {' '.join(sys.argv[1:])}".strip())
    if "--accuracy" in sys.argv[1:]:
        quick = "--quick" in sys.argv[1:]
        table = accuracy_table(count=2200 if quick else 10000, reference_count=440 if quick else 2200,
                               repeats=1 if quick else 2)
        print(table.to_string(float_format="%.3g"))
        print("\nat equal accuracy (the fastest floewarp setting as accurate on both counts):")
        print(at_equal_accuracy(table).to_string(float_format="%.3g"))
        return 0
    cases = floewarp.validate_cases(paper_cases()[["frequency", "amplitude", "c_d"]])
    compile_numba()
    started = time.perf_counter()
    mine = simulate_numba(cases)
    numba_seconds = time.perf_counter() - started
    started = time.perf_counter()
    theirs = floewarp.simulate(cases).summary
    floewarp_seconds = time.perf_counter() - started
    table = pd.DataFrame({"numba_n": mine["n_collisions"], "floewarp_n": theirs["n_collisions"],
                          "numba_v_col": mine["v_col_mean"], "floewarp_v_col": theirs["v_col_mean"]})
    print(table.to_string(float_format="%.4g"))
    same = (table["numba_n"] == table["floewarp_n"]).sum()
    print(f"collision counts equal in {same} of {len(table)} cases; numba {numba_seconds:.2f} s, floewarp {floewarp_seconds:.2f} s")


if __name__ == "__main__":
    sys.exit(main())
