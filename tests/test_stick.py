"""matplotlib stick figures of the robots draw what the kinematics say."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from seqbook.config import rng  # noqa: E402
from seqbook.robots import humanoid as H  # noqa: E402
from seqbook.robots import puma560 as P  # noqa: E402
from seqbook.tasks import tutor  # noqa: E402
from seqbook.viz import stick  # noqa: E402


@pytest.fixture
def ax3d():
    fig = plt.figure()
    yield fig.add_subplot(projection="3d")
    plt.close(fig)


def test_humanoid_lines_follow_the_segments(ax3d):
    q = np.r_[0.2, 0.8, H.IK_REST]
    artists = stick.draw_humanoid(ax3d, q, obj="ball")
    lines = [a for a in artists if hasattr(a, "get_data_3d")][4:]  # after the 4 table legs
    seg = H.segments(q)
    assert len(lines) == seg.shape[0]
    for ln, s in zip(lines, seg, strict=True):
        x, y, z = ln.get_data_3d()
        np.testing.assert_allclose(np.c_[x, y, z], s)
    # thicker links get thicker lines
    widths = [ln.get_linewidth() for ln in lines]
    i, j = H.SEGMENT_NAMES.index("torso"), H.SEGMENT_NAMES.index("gaze")
    assert widths[i] > widths[j]
    assert ax3d.get_xlabel() == "x [m]"


def test_puma_and_sequence(ax3d):
    lines = stick.draw_puma(ax3d, P.qr)
    seg = P.segments(P.qr)
    assert len(lines) == seg.shape[0]
    np.testing.assert_allclose(np.c_[lines[-1].get_data_3d()], seg[-1])
    d = tutor.demonstrate("lift", rng(0))
    fig = plt.figure()
    ax = fig.add_subplot(projection="3d")
    out = stick.draw_humanoid_sequence(ax, H.unscale_joints(d.sense), d.obj_pos, every=10)
    n_snap = len(np.unique(np.r_[np.arange(0, len(d.sense), 10), len(d.sense) - 1]))
    robot_lines = [a for a in out if hasattr(a, "get_alpha") and hasattr(a, "get_data_3d")]
    alphas = sorted({round(a.get_alpha(), 6) for a in robot_lines if a.get_alpha() is not None})
    assert len(alphas) == n_snap and alphas[-1] == 1.0
    plt.close(fig)


def test_bad_input(ax3d):
    fig, ax2d = plt.subplots()
    with pytest.raises(TypeError, match="3-D axis"):
        stick.draw_puma(ax2d)
    plt.close(fig)
    with pytest.raises(ValueError, match=r"\(S, 2, 3\)"):
        stick.draw_segments(ax3d, np.zeros((3, 3)))
    with pytest.raises(ValueError, match="obj"):
        stick.draw_humanoid(ax3d, obj="cup", obj_pos=[0.1, 0, 0.25])
    with pytest.raises(ValueError, match="every"):
        stick.draw_humanoid_sequence(ax3d, np.zeros((5, 10)), every=0)
