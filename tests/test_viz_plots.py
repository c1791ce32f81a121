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
