"""Figure details a reader sees: legends beside the data, plain log-axis labels, the ΔSurge/s0 = 1
contour without stray pieces, and progress bars on long runs."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

import floewarp  # noqa: E402
from floewarp import figures  # noqa: E402


def test_legends_sit_outside_the_data():
    """The figures' legends are anchored right of the axes, so they cover no data point."""
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="data")
    figures.legend_outside(ax)
    fig.canvas.draw()
    legend = ax.get_legend().get_window_extent()
    assert legend.x0 > ax.get_window_extent().x1
    plt.close(fig)


def test_log_axes_are_labelled_with_plain_numbers():
    """A log axis of separations shows 20, 50, 100, 200, not 2×10¹ or 10²."""
    fig, ax = plt.subplots()
    ax.plot([1, 2], [20, 250])
    ax.set_yscale("log")
    figures.plain_log_labels(ax.yaxis)
    fig.canvas.draw()
    labels = [t.get_text() for t in ax.get_yticklabels() if t.get_text()]
    assert "200" in labels and "100" in labels
    assert not any("times" in t or "×" in t or "^" in t for t in labels)
    plt.close(fig)


def test_contour_keeps_the_boundary_and_drops_stray_pieces():
    """Of the level-1 contour of a field with one long boundary and a small noisy bump, only the
    long path is kept; cells where the predictor is undefined (NaN) draw nothing."""
    x = np.geomspace(1.5, 15, 40)
    y = np.linspace(0.1, 3, 40)
    X, Y = np.meshgrid(x, y)
    field = Y / (0.5 + 0.1 * X)
    field += 2.0 * np.exp(-((np.log(X) - np.log(8)) ** 2 + (Y - 2.7) ** 2) / 0.005)
    paths = figures._long_contour_paths(x, y, field, 1.0)
    assert len(paths) == 1 and np.ptp(paths[0][:, 0]) > 10
    field[:, :5] = np.nan
    paths = figures._long_contour_paths(x, y, field, 1.0)
    assert all(path[:, 0].min() >= x[4] for path in paths)


def test_a_long_simulation_shows_a_progress_bar(capsys):
    """simulate(progress=True) counts the finished cases on stderr as it goes."""
    cases = pd.DataFrame({"frequency": np.linspace(0.6, 1.4, 64), "duration": 10.0})
    floewarp.simulate(cases, progress=True, max_step_periods=0.25)
    err = capsys.readouterr().err
    assert "64/64" in err and "cases" in err
