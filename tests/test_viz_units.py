"""Figures of units, gates and PB with labelled segments: what is drawn, labelled and refused."""

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from seqbook.viz import units  # noqa: E402

T = 60
LABELS = np.repeat(["reach", "grasp", "lift", "reach"], [10, 15, 25, 10])


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def _segment_patches(ax):
    return [p for p in ax.patches if p.get_gid() == units.SEGMENT_GID]


def _segment_names(ax):
    return [t.get_text() for t in ax.texts if t.get_gid() == units.SEGMENT_GID]


def _data_lines(ax):
    return [ln for ln in ax.lines if ln.get_gid() != units.SEGMENT_GID]


def _boundaries(ax):
    return [ln for ln in ax.lines if ln.get_gid() == units.SEGMENT_GID]


def _ticks_readable(ax):
    labels = ax.get_xticklabels() + ax.get_yticklabels()
    return all(t.get_fontsize() >= 9 for t in labels)


def test_as_segments_from_labels_and_tuples():
    assert units.as_segments(LABELS) == [
        (0, 10, "reach"),
        (10, 25, "grasp"),
        (25, 50, "lift"),
        (50, 60, "reach"),
    ]
    assert units.as_segments([(0, 3, "a"), (3, 5, 7)], T=5) == [(0, 3, "a"), (3, 5, "7")]
    with pytest.raises(ValueError, match="start < stop"):
        units.as_segments([(4, 4, "a")])
    with pytest.raises(ValueError, match="at or before the last step T = 5"):
        units.as_segments([(0, 6, "a")], T=5)
    colours = units.segment_colors(LABELS)
    assert list(colours) == ["reach", "grasp", "lift"]  # a repeated name keeps its colour


def test_raster_draws_data_colorbar_labels_and_band(ax):
    rng = np.random.default_rng(0)
    A = rng.uniform(size=(T, 5))
    units.raster(ax, A, segments=LABELS, unit_labels=[f"$c_{i}$" for i in range(5)], title="slow")
    im = ax.images[-1]
    np.testing.assert_array_equal(im.get_array(), A.T)
    assert im.get_extent() == [0.0, 60.0, 0.5, 5.5]  # step k fills [k, k + 1), unit i row i + 1
    assert im.colorbar is not None and im.colorbar.ax.get_ylabel() == "activation $a_i(t)$"
    assert "$" in ax.get_xlabel() and "$" in ax.get_ylabel()
    assert [t.get_text() for t in ax.get_yticklabels()] == [f"$c_{i}$" for i in range(5)]
    band = _segment_patches(ax)
    assert len(band) == 4 and _segment_names(ax) == ["reach", "grasp", "lift", "reach"]
    assert band[0].get_facecolor() == band[3].get_facecolor() != band[1].get_facecolor()
    # the band covers exactly its steps: [25, 50) for "lift"
    xs = band[2].get_xy()[:, 0]
    assert (xs.min(), xs.max()) == (25.0, 50.0)
    assert _ticks_readable(ax)


def test_raster_without_colorbar_and_bad_input(ax):
    units.raster(ax, np.zeros((T, 3)), colorbar=False, dt=0.05, time_unit="s")
    assert ax.images[-1].colorbar is None and ax.get_xlabel() == "time $t$ (s)"
    with pytest.raises(ValueError, match="unit_labels must name the 3 units"):
        units.raster(ax, np.zeros((T, 3)), unit_labels=["a"])
    with pytest.raises(ValueError, match=r"shape \(T, n\)"):
        units.raster(ax, np.zeros((2, 3, 4)))
    with pytest.raises(ValueError, match="at or before the last step T = 60"):
        units.raster(ax, np.zeros((T, 3)), segments=[(0, 61, "x")])
    with pytest.raises(ValueError, match="dt must be"):
        units.raster(ax, np.zeros((T, 3)), dt=0)


def test_time_courses_lines_legend_and_shaded_segments(ax):
    x = np.stack([np.sin(np.arange(T) / 5), np.cos(np.arange(T) / 5)], axis=1)
    units.time_courses(
        ax, x, segments=LABELS, dt=0.1, time_unit="s", symbol=r"\theta", ylabel=r"$\theta$ (rad)"
    )
    assert len(ax.lines) == 2
    np.testing.assert_allclose(ax.lines[0].get_xdata(), 0.1 * np.arange(T))
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), x[:, 1])
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [r"$\theta_{1}$", r"$\theta_{2}$"]
    spans = _segment_patches(ax)
    assert len(spans) == 4 and all(p.get_alpha() < 0.5 for p in spans)
    assert _segment_names(ax) == ["reach", "grasp", "lift", "reach"]
    assert ax.get_xlim() == pytest.approx((0.0, 6.0))
    assert ax.get_xlabel() == "time $t$ (s)" and _ticks_readable(ax)
    with pytest.raises(ValueError, match="labels must name the 2 signals"):
        units.time_courses(ax, x, labels=["a", "b", "c"])


def test_gate_openings_stacked_or_lines(ax):
    g = np.random.default_rng(1).uniform(size=(T, 3))
    units.gate_openings(ax, g / g.sum(axis=1, keepdims=True), segments=LABELS)
    assert len(ax.collections) == 3 and len(_data_lines(ax)) == 0  # stacked areas, softmax gates
    assert len(_boundaries(ax)) == 3  # dotted lines between the 4 segments
    assert ax.get_ylim() == (0.0, 1.0) and ax.get_ylabel() == "gate opening $g_i$"
    assert len(_segment_patches(ax)) == 4
    fig2, ax2 = plt.subplots()
    units.gate_openings(ax2, g)  # rows do not sum to 1: lines
    assert len(ax2.lines) == 3 and len(ax2.collections) == 0
    plt.close(fig2)
    with pytest.raises(ValueError, match=r"gate openings in \[0, 1\]"):
        units.gate_openings(ax, g + 1.0)


def test_autocorrelations_marks_the_times(ax):
    k = np.arange(50)
    rho = np.stack([0.9**k, 0.5**k], axis=1)
    tau = -1 / np.log([0.9, 0.5])
    units.autocorrelations(ax, rho, labels=["slow", "fast"], tau=[tau[0], np.inf])
    data = [ln for ln in ax.lines if ln.get_label() in ("slow", "fast")]
    np.testing.assert_array_equal(data[1].get_ydata(), rho[:, 1])
    markers = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(data) == 2 and len(markers) == 1  # no marker for an undecayed unit
    assert markers[0].get_xdata()[0] == pytest.approx(tau[0])
    assert markers[0].get_ydata()[0] == pytest.approx(np.exp(-1))
    assert ax.get_ylabel() == r"autocorrelation $\rho(k)$" and ax.get_xlabel() == "lag $k$"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["slow", "fast", "$1/e$"]
    with pytest.raises(ValueError, match=r"tau must have shape \(2,\)"):
        units.autocorrelations(ax, rho, tau=[1.0])


def test_segment_spans_bad_input(ax):
    with pytest.raises(ValueError, match="style must be"):
        units.segment_spans(ax, LABELS, style="dots")
    with pytest.raises(ValueError, match="no entry for segment name"):
        units.segment_spans(ax, LABELS, colors={"reach": "r"})


def test_primitive_figure_rows_colorbars_and_segments(tmp_path):
    rng = np.random.default_rng(2)
    joints = rng.normal(size=(T, 3))
    panels = [
        {"kind": "lines", "data": joints, "extra": joints + 0.1, "ylabel": "joints"},
        {"kind": "gates", "data": np.full((T, 2), 0.5)},
        {
            "kind": "raster",
            "data": rng.uniform(size=(T, 12)),
            "ylabel": "fast units",
            "cbar_label": "$a^f$",
        },
        {
            "kind": "raster",
            "data": rng.uniform(size=(T, 4)),
            "ylabel": "slow units",
            "colorbar": False,
        },
    ]
    fig, axes = units.primitive_figure(panels, segments=LABELS, title="episode")
    assert len(axes) == 4
    assert len(_data_lines(axes[0])) == 6  # teacher solid + network dashed
    assert [len(_boundaries(a)) for a in axes] == [3, 3, 3, 3]
    assert [a.get_ylabel() for a in axes] == [
        "joints",
        "gate opening $g_i$",
        "fast units",
        "slow units",
    ]
    assert axes[2].images[0].colorbar.ax.get_ylabel() == "$a^f$"
    assert axes[3].images[0].colorbar is None
    # names once, in the band on top; shaded spans in the line panel
    assert _segment_names(axes[0]) == ["reach", "grasp", "lift", "reach"]
    assert all(_segment_names(a) == [] for a in axes[1:])
    assert len(_segment_patches(axes[0])) == 8  # 4 shaded + 4 in the band
    # one time axis, labelled once at the bottom
    assert all(a.get_xlim() == (0.0, 60.0) for a in axes)
    assert axes[-1].get_xlabel() == "time step $t$" and axes[0].get_xlabel() == ""
    assert all(_ticks_readable(a) for a in axes)
    fig.savefig(tmp_path / "panel.png", dpi=50)
    assert (tmp_path / "panel.png").stat().st_size > 1000
    plt.close(fig)


def test_primitive_figure_bad_input():
    with pytest.raises(ValueError, match="non-empty list"):
        units.primitive_figure([])
    with pytest.raises(ValueError, match="'kind' in"):
        units.primitive_figure([{"kind": "bars", "data": np.zeros((5, 1))}])
    with pytest.raises(ValueError, match="same T steps, got lengths \\[5, 6\\]"):
        units.primitive_figure(
            [
                {"kind": "lines", "data": np.zeros((5, 1))},
                {"kind": "raster", "data": np.zeros((6, 2))},
            ]
        )
    with pytest.raises(ValueError, match="height_ratios must have 1"):
        units.primitive_figure([{"kind": "lines", "data": np.zeros((5, 1))}], height_ratios=[1, 2])
    plt.close("all")


def test_docstring_examples_run():
    import doctest

    res = doctest.testmod(units)
    assert res.attempted > 0 and res.failed == 0
