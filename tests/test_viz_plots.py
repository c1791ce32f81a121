import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from seqbook.viz import plots  # noqa: E402
from seqbook.viz.tables import claims_table  # noqa: E402


def test_loss_curve_draws_log_axis():
    fig, ax = plt.subplots()
    plots.loss_curve(ax, [1.0, 0.5, 0.1], label="train")
    assert ax.get_yscale() == "log" and ax.get_xlabel() == "epoch"
    np.testing.assert_array_equal(ax.lines[0].get_ydata(), [1.0, 0.5, 0.1])
    plt.close(fig)
    with pytest.raises(ValueError, match="1-D"):
        plots.loss_curve(ax, np.zeros((2, 2)))


def test_sequences_teacher_and_network():
    fig, ax = plt.subplots()
    t = np.linspace(0, 1, 20)
    target = np.stack([np.sin(t), np.cos(t)], axis=1)
    plots.sequences(ax, target, target + 0.1, dt=0.1, time_unit="s")
    assert len(ax.lines) == 4 and ax.lines[1].get_linestyle() == "--"
    assert ax.get_xlabel() == "time (s)"
    with pytest.raises(ValueError, match="generated must have shape"):
        plots.sequences(ax, target, target[:, :1])
    plt.close(fig)


def test_claims_table_text_and_html():
    t = claims_table(
        [
            {"claim": "x < 1", "paper": 0.5, "ours": 0.25, "holds": True},
            {"claim": "y", "paper": "a", "ours": "b", "holds": False},
        ]
    )
    s = str(t)
    assert "x < 1" in s and "✓" in s and "✗" in s
    assert "<table>" in t._repr_html_()


def test_book_style_sets_readable_sizes_and_restores():
    import matplotlib as mpl

    old = plots.book_style()
    try:
        for key in ("xtick.labelsize", "ytick.labelsize", "legend.fontsize", "font.size"):
            assert float(mpl.rcParams[key]) >= 9, key
    finally:
        mpl.rcParams.update(old)


def test_trajectory_arrows_show_the_direction_of_travel():
    from seqbook.viz import rnn

    ph = np.linspace(0, 2 * np.pi, 40)
    circle = np.stack([np.sin(ph), 1 - np.cos(ph)], axis=1)
    mirrored = circle * [-1, 1]
    fig, (a, b) = plt.subplots(1, 2)
    rnn.trajectory_2d(a, circle)
    rnn.trajectory_2d(b, mirrored)
    arrows_a = [t for t in a.texts if getattr(t, "arrow_patch", None) is not None]
    arrows_b = [t for t in b.texts if getattr(t, "arrow_patch", None) is not None]
    assert len(arrows_a) == len(arrows_b) == 4
    # each arrow points from xytext to xy: along the path; the mirrored circle's point the other way
    da = np.array([np.subtract(t.xy, t.xyann) for t in arrows_a])
    db = np.array([np.subtract(t.xy, t.xyann) for t in arrows_b])
    np.testing.assert_allclose(db[:, 0], -da[:, 0])
    np.testing.assert_allclose(db[:, 1], da[:, 1])
    assert np.all(np.abs(da[:, 0]) > 0)
    none = plt.figure().add_subplot()
    rnn.trajectory_2d(none, circle, arrows=0)
    assert not none.texts
    plt.close("all")


def test_mark_empty_writes_its_note_on_the_axes():
    fig, ax = plt.subplots()
    ax.set(xlabel="x (m)")
    plots.mark_empty(ax, "no transition generated")
    texts = [t.get_text() for t in ax.texts]
    assert texts == ["no transition generated"] and ax.get_xlabel() == "x (m)"
    with pytest.raises(ValueError, match="non-empty message"):
        plots.mark_empty(ax, "  ")
    plt.close(fig)
