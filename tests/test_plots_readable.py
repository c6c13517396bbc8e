"""Pictures that show something: a collinear street graph keeps a readable frame, projected
coordinates are drawn from the graph's corner without a 1e6 offset, and size plots join only
points of one instance family."""

from __future__ import annotations

import numpy as np
import pytest

pytestmark = pytest.mark.unit


def test_frame_of_a_collinear_graph_has_height():
    from mobopt.plotting.drones import _frame

    x0, x1, y0, y1 = _frame(np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]]), 5.0)
    assert x0 <= -5.0 and x1 >= 105.0
    assert (y1 - y0) >= (x1 - x0) / 5.0 - 1e-9 and y0 < 0.0 < y1
    x0, x1, y0, y1 = _frame(np.array([[0.0, 0.0], [100.0, 80.0]]), 0.0)
    assert (x0, x1, y0, y1) == (0.0, 100.0, 0.0, 80.0)  # a 2-D graph keeps its own extent


def test_street_map_axes_have_no_offset(tmp_path):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from mobopt import api
    from mobopt.plotting.drones import _axis_label

    assert _axis_label("x", 484344.2) == "x - 484,344 (m)" and _axis_label("y", 0.0) == "y (m)"
    inst = api.load("kdd-campolide")
    captured = {}
    import matplotlib.figure

    real = matplotlib.figure.Figure.savefig

    def keep(fig, *a, **k):
        fig.canvas.draw()
        captured["axes"] = [ax for ax in fig.axes if ax.get_xlabel()]
        return real(fig, *a, **k)

    matplotlib.figure.Figure.savefig = keep
    try:
        api_plot = __import__("mobopt.problems", fromlist=["plot"]).plot
        api_plot(inst, [], str(tmp_path / "c.png"))
    finally:
        matplotlib.figure.Figure.savefig = real
    for ax in captured["axes"]:
        assert ax.xaxis.get_offset_text().get_text() == ""
        assert ax.yaxis.get_offset_text().get_text() == ""
        assert ax.get_ylim()[1] < 1e5  # drawn from the graph's corner, not in raw projected metres


def test_size_plot_lines_stay_within_one_run(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    from mobopt.benchmarks import report

    rows = [
        {"problem": "kdd", "run": run, "method": "greedy", "size": size, "gap_to_best": gap}
        for run, size, gap in (("grid", 25, 0.0), ("grid", 100, 0.1), ("street", 360, 0.3))
    ]
    lines = []
    import matplotlib.axes

    real = matplotlib.axes.Axes.plot

    def spy(ax, *a, **k):
        lines.append((list(a[0]), k.get("label")))
        return real(ax, *a, **k)

    monkeypatch.setattr(matplotlib.axes.Axes, "plot", spy)
    assert report._plot_vs_size(rows, tmp_path / "g.png", "gap_to_best", "gap", False)
    assert sorted(lines) == [([25, 100], "greedy (grid)"), ([360], "greedy (street)")]
