"""Matplotlib figures of the validation (in the style of the paper's Figs. 10–13), sweeps,
measurements, attenuation and calibration, written as PNG files.

The figures are drawn on ``matplotlib.figure.Figure`` objects, not through pyplot: writing a
figure file never switches the backend of the caller's session (a notebook keeps its own) and
leaves no figure open in pyplot's registry. This module draws tables it is given and imports
nothing from floewarp but the paper's test conditions (``floewarp.paper``) and the version.

Every PNG records where it came from (``save_figure``), in its text chunks: ``Software`` (the
floewarp version), ``Source`` (the command that drew it) and ``floewarp-figure-code`` (a hash of
each source file that drew it: this module, and the study script where the figure is a
study's), so that a shipped figure can be checked against today's code (``figure_provenance``,
tests/test_docs.py) and redrawn by ``studies/make_figures.py``.
"""

from __future__ import annotations

import hashlib
import os
import shlex
import sys
from pathlib import Path

import contourpy
import matplotlib
import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Rectangle
from matplotlib.ticker import FixedLocator, LogLocator, NullFormatter, ScalarFormatter
from PIL import Image

from .paper import paper_cases
from .version import __version__

REGIME_COLOURS = {"I": "#bbbbbb", "II": "#9fd89f", "III": "#c9a8e0"}
TARGET_AMPLITUDES_MM = (10, 20, 40)


def _subplots(*grid, **options):
    """(figure, axes) as ``pyplot.subplots`` gives them, on a Figure of its own (see above) with an
    Agg canvas (PNG files; the layout engine then reuses one renderer instead of drawing twice)."""
    figsize = options.pop("figsize", None)
    figure = Figure(figsize=figsize)
    FigureCanvasAgg(figure)
    return figure, figure.subplots(*grid, **options)


def _wavelength_axis(ax):
    """Log λ/D axis with plain tick labels."""
    ax.set_xscale("log")
    ax.xaxis.set_major_locator(FixedLocator([1.5, 2, 3, 4, 6, 8, 10, 15]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("λ / D")


def plain_log_labels(axis):
    """Plain numbers (20, 50, 200) on a log axis, not 2×10¹."""
    formatter = ScalarFormatter()
    formatter.set_scientific(False)
    axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
    axis.set_major_formatter(formatter)
    axis.set_minor_formatter(NullFormatter())


def legend_outside(ax, **options):
    """The axes' legend to the right of the plot, where it covers no data."""
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, **options)


def _long_contour_paths(x, y, values, level, keep=0.25):
    """The contour paths of ``values`` = ``level`` on the grid (x, y), without the short stray
    pieces: only paths at least ``keep`` × the longest one (in grid cells) are returned."""
    generator = contourpy.contour_generator(np.log(x), y, np.ma.masked_invalid(values))
    lines = [line for line in generator.lines(level) if len(line) > 1]
    if not lines:
        return []
    dx = np.diff(np.log(x)).mean() if len(x) > 1 else 1.0
    dy = np.diff(y).mean() if len(y) > 1 else 1.0
    lengths = [np.hypot(np.diff(line[:, 0]) / dx, np.diff(line[:, 1]) / dy).sum() for line in lines]
    longest = max(lengths)
    return [np.column_stack([np.exp(line[:, 0]), line[:, 1]]) for line, length in zip(lines, lengths)
            if length >= keep * longest]


def _edges(trajectory, diameter=0.4):
    """In-plane closest edges X_1r = X1 + D/2 and X_2f = X2 − D/2 [m] (Eq. 2)."""
    return trajectory["X1"] + diameter / 2, trajectory["X2"] - diameter / 2


def _displacement_panel(ax, result, label, colour_1="tab:blue", colour_2="tab:green", style="-", name=None):
    trajectory = result.trajectories[result.trajectories["case"] == label]
    x1r, x2f = _edges(trajectory, result.summary.loc[label, "diameter"])
    ax.plot(trajectory["t"], 1000 * x1r, style, color=colour_1, lw=0.8, label=f"$X_{{1,r}}$ {name or ''}".strip())
    ax.plot(trajectory["t"], 1000 * x2f, style, color=colour_2, lw=0.8, label=f"$X_{{2,f}}$ {name or ''}".strip())
    events = result.events[result.events["case"] == label]
    if len(events):
        at = np.interp(events["t"], trajectory["t"], 1000 * x1r)
        ax.plot(events["t"], at, "o", color="red", ms=4, label="collision" if name is None else None)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("x [mm]")


def agreement_map(ax, table):
    """Fig. 12 style: observed regimes as background, model agreement as markers."""
    for _, row in table.iterrows():
        ax.scatter(row["wavelength_over_D"], row["paper_a_over_s0"], s=900, marker="s",
                   color=REGIME_COLOURS[row["paper_regime"]], zorder=1)
    agree = table["model_regime"] == table["paper_regime"]
    matches_model = table["regime_ok"]
    ax.scatter(table.loc[agree, "wavelength_over_D"], table.loc[agree, "paper_a_over_s0"], color="black", zorder=3,
               label="model regime = observed")
    ax.scatter(table.loc[~agree & matches_model, "wavelength_over_D"], table.loc[~agree & matches_model, "paper_a_over_s0"],
               color="red", marker="^", zorder=3, label="differs from observed, as the paper's model does")
    ax.scatter(table.loc[~matches_model, "wavelength_over_D"], table.loc[~matches_model, "paper_a_over_s0"],
               color="red", marker="x", s=80, zorder=3, label="differs from the paper's model")
    for regime, colour in REGIME_COLOURS.items():
        ax.scatter([], [], s=120, marker="s", color=colour, label=f"observed regime {regime}")
    _wavelength_axis(ax)
    ax.set_ylabel("nominal a/s₀ (measured a_m is 14 % lower)")
    ax.set_yticks([0.5, 1, 2])
    legend_outside(ax)


def write_validation_figures(out: Path, table, fig10, extended, sensitivity) -> list[Path]:
    """Write the five validation figures as PNG into ``out``; returns their paths."""
    paths = []

    fig, ax = _subplots(figsize=(9.5, 4.5))
    agreement_map(ax, table)
    ax.set_title("Model regimes against the paper's observations (cf. Fig. 12)")
    paths.append(_save(fig, out / "fig12_agreement.png"))

    fig, axes = _subplots(2, 1, figsize=(9, 6), sharex=True)
    for ax, label in zip(axes, fig10.summary.index):
        row = fig10.summary.loc[label]
        _displacement_panel(ax, fig10, label)
        ax.set_title(f"λ/D = 3.9, a/s₀ = 1, c_d = {row['c_d']:g}: f_col = {row['f_col']:.3f} Hz (cf. Fig. 10)", fontsize=9)
    axes[0].legend(fontsize=7, ncol=3)
    paths.append(_save(fig, out / "fig10_displacements.png"))

    fig, axes = _subplots(2, 3, figsize=(12, 6), sharex=True)
    for column, amplitude_mm in enumerate(TARGET_AMPLITUDES_MM):
        rows = table[np.isclose(table["paper_a_over_s0"], amplitude_mm / 20)]
        for row_index, (name, low, high, unit, scale) in enumerate(
            (("f_col", "paper_f_col_min", "paper_f_col_max", "Hz", 1.0),
             ("v_col_mean", "paper_v_col_min", "paper_v_col_max", "mm/s", 1000.0))):
            ax = axes[row_index, column]
            ii = rows[rows["paper_regime"] == "II"]
            if len(ii):
                ax.fill_between([ii["frequency"].min() - 0.03, ii["frequency"].max() + 0.03],
                                scale * ii[low].iloc[0], scale * ii[high].iloc[0], color="gold", alpha=0.3,
                                label="paper: measured range, regime II")
            ax.plot(rows["frequency"], scale * rows[name].fillna(0), "o", color="goldenrod", label="floewarp")
            none = rows["n_collisions"] == 0
            ax.plot(rows.loc[none, "frequency"], np.zeros(none.sum()), "kx", label="no collision")
            printed = rows["paper_v_col" if name == "v_col_mean" else "paper_f_col"]
            ax.plot(rows["frequency"], scale * printed, "^", mfc="none", color="k", label="paper: printed value")
            ax.set_ylabel(f"{'mean f_col' if name == 'f_col' else 'mean V_col'} [{unit}]")
            ax.set_title(f"nominal a/s₀ = {amplitude_mm / 20:g} (measured {0.86 * amplitude_mm / 20:.2f})", fontsize=9)
            ax.set_xlabel("f [Hz]")
    axes[0, 0].legend(fontsize=7)
    paths.append(_save(fig, out / "fig11_fcol_vcol.png"))

    fig, axes = _subplots(2, 1, figsize=(11, 6), sharex=True)
    for ax, (extended_label, basic_label, title) in zip(axes, (
            ("fig13a_extended", "fig13a_basic", "λ/D = 2.0, a/s₀ = 0.5, M_d = 0.005 N, M_s = 0.002 N"),
            ("fig13b_extended", "fig13b_basic_cd1", "λ/D = 1.7, a/s₀ = 1, M_d = 0.085 N, M_s = 0.03 N; basic model c_d = 1"))):
        _displacement_panel(ax, extended, basic_label, "0.6", "0.75", "-", name="basic")
        _displacement_panel(ax, extended, extended_label, "tab:blue", "tab:green", "-", name="extended")
        row = extended.summary.loc[extended_label]
        ax.set_title(f"{title}: separation {1000 * row['separation_mean']:.0f} mm (cf. Fig. 13)", fontsize=9)
        legend_outside(ax)
    paths.append(_save(fig, out / "fig13_extended.png"))

    fig, axes = _subplots(3, 3, figsize=(14, 8), sharex="col")
    for column, (axis, label) in enumerate((("t_s", "t_s [s]"), ("beta", "β"), ("phase", "φ₀ [rad]"))):
        rows = sensitivity[sensitivity["axis"] == axis].sort_values("value")
        axes[0, column].axhspan(21.5 / 22, 1.02, color="gold", alpha=0.4, label="paper's basic model: 22/22")
        axes[0, column].plot(rows["value"], rows["regime_match_fraction"], "o-", label="floewarp")
        axes[0, column].set_ylim(0, 1.05)
        axes[0, column].set_ylabel("regimes as paper's model")
        axes[1, column].axhspan(0.143 * 0.99, 0.143 * 1.01, color="gold", alpha=0.4, label="paper: 0.143 Hz ± 1 %")
        axes[1, column].plot(rows["value"], rows["fig10_f_col"], "o-", label="floewarp")
        axes[1, column].set_ylabel("Fig. 10 f_col [Hz]")
        for target, name in ((34, "13a"), (210, "13b")):
            axes[2, column].axhspan(target * 0.85, target * 1.15, color="gold", alpha=0.3,
                                    label=f"paper: Fig. {name} {target} mm ± 15 %" if name == "13a" else "paper: Fig. 13b 210 mm ± 15 %")
        axes[2, column].plot(rows["value"], 1000 * rows["fig13a_separation"], "o-", label="floewarp, Fig. 13a")
        axes[2, column].plot(rows["value"], 1000 * rows["fig13b_separation"], "s-", label="floewarp, Fig. 13b")
        axes[2, column].set_yscale("log")
        plain_log_labels(axes[2, column].yaxis)
        axes[2, column].set_ylabel("separation [mm]")
        axes[2, column].set_xlabel(label)
    for row in range(3):
        legend_outside(axes[row, 2])
    fig.suptitle("Sensitivity of the reported results to the envelope (one input at a time; gold bands: the paper)")
    paths.append(_save(fig, out / "sensitivity_envelope.png"))
    return paths


def _save(fig, path: Path, layout: bool = True) -> Path:
    if layout:
        fig.tight_layout()
    return save_figure(fig, path, dpi=120)


#: The PNG text key of the hashes of the code that drew a figure.
CODE_KEY = "floewarp-figure-code"


def code_hash(path) -> str:
    """The first 16 hex digits of the SHA-256 of a source file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()[:16]


def drawing_command() -> str:
    """The command line that is running, as a user would type it: ``floewarp ...`` for the
    console script, ``python studies/x.py ...`` for a script (its path relative to the working
    folder where it lies below it)."""
    program = sys.argv[0] if sys.argv and sys.argv[0] else "python"
    arguments = sys.argv[1:]
    if Path(program).name == "floewarp":
        return shlex.join(["floewarp", *arguments])
    if program.endswith(".py"):
        relative = os.path.relpath(program)
        return shlex.join(["python", program if relative.startswith("..") else relative, *arguments])
    return shlex.join(["python", program, *arguments])


def save_figure(fig, path, dpi: int = 120, study=None) -> Path:
    """Write ``fig`` as a PNG at ``path`` [dpi] with its provenance in the PNG's text chunks:
    Software (floewarp's version), Source (``drawing_command``) and CODE_KEY, the hashes of this
    module and of ``study`` (the ``__file__`` of the study script that drew it, if one did), each
    as ``name:hash`` with the name relative to the repository (``floewarp/figures.py``,
    ``studies/x.py``)."""
    code = [f"floewarp/figures.py:{code_hash(__file__)}"]
    if study is not None:
        code.append(f"studies/{Path(study).name}:{code_hash(study)}")
    fig.savefig(path, dpi=dpi, metadata={"Software": f"floewarp {__version__}", "Source": drawing_command(),
                                         CODE_KEY: " ".join(code)})
    return Path(path)


def figure_provenance(path) -> dict:
    """The provenance ``save_figure`` wrote into a PNG: {"Software", "Source", CODE_KEY: {name: hash}}
    (each missing key absent; an empty dict for a PNG written without it)."""
    with Image.open(path) as image:
        text = dict(getattr(image, "text", {}) or {})
    if CODE_KEY in text:
        text[CODE_KEY] = dict(item.rsplit(":", 1) for item in text[CODE_KEY].split())
    return text


def _cell_grid(cells, column):
    """(λ/D, a/s0, values) as 2D arrays for pcolormesh from a per-cell table of a 2-axis sweep."""
    table = cells.pivot_table(index="a_over_s0", columns="wavelength_over_D", values=column, aggfunc="first", dropna=False)
    return table.columns.to_numpy(), table.index.to_numpy(), table.to_numpy()


def _paper_points(ax):
    cases = paper_cases()
    markers = {"I": ("x", "black"), "II": ("o", "tab:green"), "III": ("s", "purple")}
    for regime, (marker, colour) in markers.items():
        chosen = cases[cases["paper_regime"] == regime]
        ax.scatter(chosen["paper_wavelength"] / 0.4, chosen["amplitude"] / 0.02, marker=marker,
                   facecolors="none" if marker != "x" else colour, edgecolors=colour if marker != "x" else None,
                   color=colour if marker == "x" else None, s=40, linewidths=1.5, label=f"paper test: {regime}", zorder=4)


#: How the maps mark the cells whose physics does not hold (most of their replicates outside it).
DOMAIN_HATCHES = {"breaking": ("////", "beyond Miche's breaking limit"),
                  "slope_short_wave": ("\\\\", "λ < 3 D: outside slope sliding's range (Eq. 5)"),
                  "table_edge": ("xx", "outside the potential forcing's table"),
                  "pair_interaction_carried": ("..", "forcing 'pair' on floes or water the pair table was not solved for")}


def domain_masks(cells) -> dict:
    """For each violation of ``floewarp.validity.VIOLATIONS`` that some cell has, a boolean grid
    (a_over_s0 × wavelength_over_D, as ``_cell_grid``) of the cells where it holds for more than
    half the replicates."""
    masks = {}
    for violation in DOMAIN_HATCHES:
        column = f"cases_{violation}"
        if column in cells and (cells[column] > 0).any():
            share = cells[column] / cells["replicates"]
            _, _, grid = _cell_grid(cells.assign(share=share), "share")
            masks[violation] = np.nan_to_num(grid) > 0.5
    return masks


def _cell_edges(centres, log: bool) -> np.ndarray:
    """Edges of the cells around ``centres`` (midpoints, geometric on a log axis; the outer cells as
    wide as their neighbours)."""
    values = np.log(centres) if log else np.asarray(centres, dtype=float)
    if len(values) == 1:
        edges = values + np.array([-0.5, 0.5]) * (0.1 if log else max(abs(values[0]) * 0.1, 1e-3))
    else:
        middle = 0.5 * (values[1:] + values[:-1])
        edges = np.concatenate([[2 * values[0] - middle[0]], middle, [2 * values[-1] - middle[-1]]])
    return np.exp(edges) if log else edges


def hatch_cells(ax, x, y, mask, hatch: str, label: str) -> list:
    """Hatch the cells of ``mask`` (shape (len(y), len(x))) of a map drawn at cell centres x (log) and
    y, one patch per run of neighbouring cells in a row; returns the patches (one legend entry,
    ``label``)."""
    x_edges, y_edges = _cell_edges(x, log=True), _cell_edges(y, log=False)
    patches = []
    for i, row in enumerate(np.asarray(mask, dtype=bool)):
        steps = np.diff(np.concatenate([[0], row.astype(int), [0]]))
        for first, stop in zip(np.flatnonzero(steps == 1), np.flatnonzero(steps == -1)):
            patch = Rectangle((x_edges[first], y_edges[i]), x_edges[stop] - x_edges[first], y_edges[i + 1] - y_edges[i],
                              fill=False, hatch=hatch, edgecolor="0.35", linewidth=0.0, zorder=3,
                              label=label if not patches else None)
            ax.add_patch(patch)
            patches.append(patch)
    return patches


def raft_overwash_overlay(ax, cells, x, y) -> None:
    """Mark, on a map drawn at cell centres x (λ/D) and y (a/s0), the cells where most replicates
    rafted (p_rafted > 0.5: orange triangles) and the cells where most were overwashed
    (p_overwash > 0.5: blue dots), beside the paper's regimes; nothing where neither happens
    (disks with barriers)."""
    for column, marker, colour, label in (("p_rafted", "^", "tab:orange", "most replicates rafted"),
                                          ("p_overwash", ".", "tab:blue", "most replicates overwashed")):
        if column not in cells or not (cells[column] > 0.5).any():
            continue
        _, _, grid = _cell_grid(cells, column)
        rows, columns = np.nonzero(np.nan_to_num(grid) > 0.5)
        ax.scatter(np.asarray(x)[columns], np.asarray(y)[rows], marker=marker, color=colour, s=28 if marker == "^" else 40,
                   label=label, zorder=5, linewidths=0)


def write_sweep_figures(out: Path, cells, config) -> list[Path]:
    """Regime-probability maps (Fig. 5 style, the paper's tests overlaid, and the ΔSurge/s0 = 1
    contour of Eq. 4 from the model's solitary-disk RAO, the cells where most replicates rafted or
    were overwashed marked, ``raft_overwash_overlay``), and f_col / V_col maps. Cells whose
    physics does not hold (``domain_masks``: beyond breaking, outside the forcing's range, the pair
    table's interaction carried to other floes or water) are hatched on every map."""
    paths = []
    x, y, predictor = _cell_grid(cells, "surge_predictor")
    masks = domain_masks(cells)
    fig, axes = _subplots(1, 3, figsize=(15, 4.6), sharey=True)
    for ax, regime, cmap in zip(axes, ("I", "II", "III"), ("Greys", "Greens", "Purples")):
        _, _, p = _cell_grid(cells, f"p_{regime}")
        mesh = ax.pcolormesh(x, y, p, cmap=cmap, vmin=0, vmax=1, shading="nearest")
        fig.colorbar(mesh, ax=ax, label=f"P(regime {regime})")
        # A contour needs at least a 2 x 2 grid; a sweep with one value on an axis draws none. The
        # predictor is NaN where the solitary disk drifts instead of surging (steep waves), and
        # only the contour's long paths are drawn, not the short pieces noise leaves near there.
        if min(predictor.shape) >= 2 and np.isfinite(predictor).sum() >= 4 and np.nanmax(predictor) > 1 > np.nanmin(predictor):
            for path in _long_contour_paths(x, y, predictor, 1.0):
                ax.plot(path[:, 0], path[:, 1], "--", color="tab:red", lw=1.2)
        for violation, mask in masks.items():
            hatch_cells(ax, x, y, mask, *DOMAIN_HATCHES[violation])
        raft_overwash_overlay(ax, cells, x, y)
        _paper_points(ax)
        _wavelength_axis(ax)
        ax.set_title(f"regime {regime}")
    axes[0].set_ylabel("a_m / s₀ (measured amplitude)")
    axes[0].plot([], [], "--", color="tab:red", label="ΔSurge/s₀ = 1 (Eq. 4, solitary-disk RAO; not drawn where that disk drifts)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=4, frameon=False)
    fig.suptitle(f"Regime probabilities over {config.replicates} replicates per cell (cf. Fig. 5)")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    paths.append(_save(fig, out / "regime_probability.png", layout=False))

    fig, axes = _subplots(1, 2, figsize=(11, 5.2), sharey=True)
    panels = (("f_col_mean", "mean f_col [Hz]", 1.0, "collision frequency f_col, mean over the replicates"),
              ("v_col_mean_mean", "mean V_col [mm/s]", 1000.0,
               "collision velocity V_col, mean over the replicates that collided\n(white: no replicate collided)"))
    for ax, (column, label, scale, title) in zip(axes, panels):
        _, _, values = _cell_grid(cells, column)
        mesh = ax.pcolormesh(x, y, scale * values, cmap="viridis", shading="nearest")
        fig.colorbar(mesh, ax=ax, label=label)
        for violation, mask in masks.items():
            hatch_cells(ax, x, y, mask, *DOMAIN_HATCHES[violation])
        _paper_points(ax)
        _wavelength_axis(ax)
        ax.set_title(title, fontsize=9)
    axes[0].set_ylabel("a_m / s₀ (measured amplitude)")
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, fontsize=8, loc="lower center", ncol=3, frameon=False)
    fig.suptitle(f"Collision statistics over {config.replicates} replicates per cell")
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    paths.append(_save(fig, out / "collision_maps.png", layout=False))
    return paths


def gap_figure(signal: pd.DataFrame, events: pd.DataFrame, path, eps: float = 0.003, title: str = ""):
    """Fig. 4 style: the gap signal with the ε band and the detected collisions."""
    fig, ax = _subplots(figsize=(9, 3.5))
    ax.plot(signal["time"], 1000 * signal["gap"], lw=0.8, label="gap s(t)")
    ax.axhline(1000 * eps, color="gray", ls="--", lw=0.8, label=f"ε = {1000 * eps:g} mm")
    at = np.interp(events["t"], signal["time"], signal["gap"])
    ax.plot(events["t"], 1000 * at, "o", color="red", label="collision")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("gap [mm]")
    ax.set_title(title, fontsize=9)
    legend_outside(ax)
    return _save(fig, Path(path))


def attenuation_figures(result, out: Path) -> list[Path]:
    """a(x) of each component (the most energetic ones, coloured by frequency) and α(f) with the
    fitted power law, one pair of panels per chain of an ``attenuate`` result."""
    paths = []
    for label, row in result.summary.iterrows():
        profile = result.profile[result.profile["chain"] == label]
        alpha = result.alpha[result.alpha["chain"] == label]
        fig, (left, right) = _subplots(1, 2, figsize=(12, 4.5))
        energetic = alpha.sort_values("amplitude_in", ascending=False).head(8)["component"]
        colours = matplotlib.colormaps["viridis"](np.linspace(0, 1, len(energetic)))
        for colour, m in zip(colours, sorted(energetic)):
            own = profile[profile["component"] == m]
            left.plot(own["x"], 1000 * own["amplitude"], color=colour, label=f"{own['frequency'].iloc[0]:.3g} Hz")
        left.set_xlabel("x into the chain [m]")
        left.set_ylabel("component amplitude a_m(x) [mm]")
        left.set_title(f"{label}: transmission {row['transmission']:.3f}, energy closure {row['energy_closure']:+.1%}", fontsize=9)
        legend_outside(left)
        # The components that carry at least 1 % of the peak's energy (the fit uses the same).
        positive = (alpha["alpha"] > 0) & (alpha["amplitude_in"] ** 2 > 0.01 * alpha["amplitude_in"].max() ** 2)
        right.loglog(alpha.loc[positive, "frequency"], alpha.loc[positive, "alpha"], "o", label="α from a_m(x)")
        plain_log_labels(right.xaxis)
        if np.isfinite(row["alpha_exponent"]):
            f = np.geomspace(alpha["frequency"].min(), alpha["frequency"].max(), 50)
            right.loglog(f, row["alpha_prefactor"] * f ** row["alpha_exponent"], "--",
                         label=f"α ∝ f^{row['alpha_exponent']:.2f}")
            right.loglog(f, row["alpha_prefactor"] * f ** 2 * (f[len(f) // 2] ** (row["alpha_exponent"] - 2)), ":",
                         color="0.6", label="f² and f⁴ (field range)")
            right.loglog(f, row["alpha_prefactor"] * f ** 4 * (f[len(f) // 2] ** (row["alpha_exponent"] - 4)), ":", color="0.6")
        right.set_xlabel("f [Hz]")
        right.set_ylabel("α [1/m]")
        right.set_title("attenuation coefficient per component", fontsize=9)
        legend_outside(right)
        paths.append(_save(fig, Path(out) / f"attenuation_{label}.png"))
    return paths


def calibration_figures(result, validation, out: Path, parameters: dict) -> list[Path]:
    """The posterior's marginals against the prior ranges, a pair plot of the drag law and ε, and
    predictive checks against each paper result (regime probabilities, f_col and V_col).

    parameters: {name: prior} of the calibrated inputs, each prior with ``low``, ``high``, ``unit``
    and ``log`` (``floewarp.calibration.PARAMETERS``), drawn in that order."""
    names = tuple(parameters)
    paths = []
    posterior = result.posterior
    weights = posterior["weight"].to_numpy()
    fig, axes = _subplots(3, 5, figsize=(16, 8.5))
    for ax, name in zip(axes.ravel(), names):
        spec = parameters[name]
        ax.hist(posterior[name], bins=25, weights=weights, range=(spec.low, spec.high), color="tab:blue", alpha=0.75)
        ax.set_xlim(spec.low, spec.high)
        ax.set_xlabel(f"{'log10 c_d(1 Hz, 20 mm)' if spec.log else name} [{spec.unit}]", fontsize=8)
        ax.set_yticks([])
    for ax in axes.ravel()[len(names):]:
        ax.axis("off")
    fig.suptitle("Posterior marginals (histograms over the prior's range: a flat one is the prior's)")
    paths.append(_save(fig, out / "posterior_marginals.png"))

    chosen = ["c0", "p", "q", "restitution", "t_s"]
    fig, axes = _subplots(len(chosen), len(chosen), figsize=(11, 11))
    for i, a in enumerate(chosen):
        for j, b in enumerate(chosen):
            ax = axes[i, j]
            if i == j:
                ax.hist(posterior[a], bins=20, weights=weights, color="tab:blue", alpha=0.75)
            else:
                ax.scatter(posterior[b], posterior[a], s=4, c=weights, cmap="viridis", alpha=0.6)
            if i == len(chosen) - 1:
                ax.set_xlabel(b)
            if j == 0:
                ax.set_ylabel(a)
    fig.suptitle("Posterior pairs: the drag law (c0 as log10), restitution, envelope end")
    paths.append(_save(fig, out / "posterior_pairs.png"))

    if validation is not None:
        fig, axes = _subplots(1, 3, figsize=(16, 4.8))
        x = np.arange(len(validation))
        labels = list(validation.index)
        observed = validation["paper_regime"].to_numpy()
        for kind, marker, shift in (("in_sample", "o", -0.15), ("held_out", "s", 0.15)):
            right = validation[f"{kind}_regime_ok"].to_numpy()
            axes[0].scatter(x[right] + shift, np.ones(right.sum()), marker=marker, color="tab:green",
                            label=f"{kind.replace('_', '-')}: right")
            axes[0].scatter(x[~right] + shift, np.zeros((~right).sum()), marker=marker, color="tab:red",
                            label=f"{kind.replace('_', '-')}: wrong")
        axes[0].set_xticks(x)
        axes[0].set_xticklabels([f"{l} ({o})" for l, o in zip(labels, observed)], rotation=90, fontsize=6)
        axes[0].set_yticks([0, 1])
        axes[0].set_yticklabels(["wrong", "right"])
        axes[0].set_title("regime predicted (posterior's most probable) against the observed one", fontsize=9)
        legend_outside(axes[0])
        regime_ii = validation["paper_regime"] == "II"
        obs = result.observed
        for ax, name, low, high, scale, unit in ((axes[1], "f_col", "paper_f_col_min", "paper_f_col_max", 1.0, "Hz"),
                                                 (axes[2], "v_col", "paper_v_col_min", "paper_v_col_max", 1000.0, "mm/s")):
            chosen_rows = np.flatnonzero(regime_ii.to_numpy())
            ax.vlines(chosen_rows, scale * obs[low].iloc[chosen_rows], scale * obs[high].iloc[chosen_rows], color="gold",
                      lw=8, alpha=0.5, label="paper: stated range")
            ax.plot(chosen_rows - 0.1, scale * validation[f"in_sample_{name}"].iloc[chosen_rows], "o", label="in-sample median")
            ax.plot(chosen_rows + 0.1, scale * validation[f"held_out_{name}"].iloc[chosen_rows], "s", label="held-out median")
            ax.set_xticks(chosen_rows)
            ax.set_xticklabels([labels[i] for i in chosen_rows], rotation=90, fontsize=6)
            ax.set_ylabel(f"{name} [{unit}]" + (" (tracked)" if name == "v_col" else ""))
            ax.set_title(f"{name} of the regime II tests", fontsize=9)
            legend_outside(ax)
        paths.append(_save(fig, out / "predictive_checks.png"))
    return paths
