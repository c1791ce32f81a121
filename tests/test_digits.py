"""seqbook.tasks.digits: Hershey digit-writing demonstrations (stand-in for Droniou et al. 2014)."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.analysis.templates import resample
from seqbook.tasks import digits as dg


def test_font_strokes_fill_the_box_with_y_up():
    for d in dg.DIGITS:
        strokes = dg.digit_strokes(d)
        pts = np.concatenate(strokes)
        assert (
            pts[:, 0].min() >= -1e-12 and pts[:, 0].max() <= 1.1 * dg.BOX[1]
        )  # the 4's bar sticks out
        assert pts[:, 1].min() >= -1e-12 and pts[:, 1].max() <= dg.BOX[0] + 1e-12
        assert np.ptp(pts[:, 1]) == pytest.approx(dg.BOX[0], rel=1e-9)  # 12 cm tall
    one = dg.digit_strokes(1)[0]
    assert one[-1, 1] < one[0, 1]  # the 1 is written downwards: its end is below its start
    assert [len(dg.digit_strokes(d)) for d in dg.DIGITS] == [1, 1, 1, 1, 2, 1, 1, 2, 1, 1]


def test_demos_format_origin_sampling_and_pen_lifts():
    d = dg.digit_demos(3, rng=np.random.default_rng(1))
    n, T, three = d.x.shape
    assert (n, three) == (30, 3) and d.xd.shape == d.x.shape and d.dt == 0.01
    assert d.labels.tolist() == [k for k in range(10) for _ in range(3)]
    np.testing.assert_allclose(d.x[:, 0], 0.0, atol=1e-15)
    assert d.lengths.max() == T and d.lengths.min() >= 60  # 0.6 s .. a few s at 100 Hz
    assert d.mask.sum() == d.lengths.sum()
    # padding holds the last point, at rest
    i = int(np.argmin(d.lengths))
    np.testing.assert_array_equal(
        d.x[i, d.lengths[i] :], np.broadcast_to(d.x[i, d.lengths[i] - 1], (T - d.lengths[i], 3))
    )
    assert np.all(d.xd[i, d.lengths[i] :] == 0)
    lifted = np.array([p[:, 2].max() for p in d.paths()])
    assert np.all(lifted[d.labels == 4] > 0.008) and np.all(lifted[d.labels == 7] > 0.008)
    assert np.all(lifted[(d.labels != 4) & (d.labels != 7)] == 0.0)
    # velocities are the central differences of the positions
    p, v = d.x[5, : d.lengths[5]], d.xd[5, : d.lengths[5]]
    np.testing.assert_allclose(v[1:-1], (p[2:] - p[:-2]) / (2 * d.dt), atol=1e-12)


def _corner_of_the_1(overlap):
    x, xd = dg.write_path(dg.digit_path(1), overlap=overlap)
    speed = np.linalg.norm(xd, axis=1)
    dist = np.linalg.norm(
        x[:, :2] - (dg.digit_strokes(1)[0][2] - dg.digit_strokes(1)[0][0]), axis=1
    )
    return speed, int(np.argmin(dist)), float(dist.min())


def test_minimum_jerk_timing_rests_at_corners_without_overlap():
    """The 1 has a corner at the top: rest-to-rest movements stop there, then speed up."""
    speed, corner, dist = _corner_of_the_1(0.0)
    assert speed[corner] < 0.01 * speed.max() and dist < 1e-6
    assert speed[0] < 0.05 * speed.max() and speed[-1] < 0.05 * speed.max()


def test_overlapping_movements_slow_down_at_corners_without_stopping():
    """With the default overlap the pen slows at the 1's corner, keeps moving, passes near it."""
    assert dg.OVERLAP > 0
    speed, corner, dist = _corner_of_the_1(dg.OVERLAP)
    assert 0.03 * speed.max() < speed[corner] < 0.3 * speed.max()
    assert dist < 0.003  # the corner is rounded by at most a few mm
    assert speed[0] < 0.05 * speed.max() and speed[-1] < 0.05 * speed.max()  # rest at both ends
    # overlapping movements take less time than the same movements one after the other
    assert len(speed) < len(_corner_of_the_1(0.0)[0])
    with pytest.raises(ValueError, match="overlap"):
        dg.write_path(dg.digit_path(1), overlap=0.6)


def test_variation_changes_shapes_but_keeps_them_recognisable():
    clean = dg.digit_demos(1, variation=dg.NO_VARIATION)
    varied = dg.digit_demos(4, rng=np.random.default_rng(2))
    tmpl = np.stack([resample(p[:, :2], 64) for p in clean.paths()])
    shapes = np.stack([resample(p[:, :2], 64) for p in varied.paths()])
    dist = np.linalg.norm(shapes[:, None] - tmpl[None], axis=-1).mean(-1)  # (40, 10)
    own = dist[np.arange(40), varied.labels]
    assert np.all(own > 1e-4)  # every demonstration differs from the font
    assert np.mean(np.argmin(dist, axis=1) == varied.labels) >= 0.9
    again = dg.digit_demos(4, rng=np.random.default_rng(2))
    np.testing.assert_array_equal(again.x, varied.x)


def test_rotation_turns_the_path_about_its_start():
    a = dg.digit_demos(1, digits=[2], variation=dg.NO_VARIATION)
    b = dg.digit_demos(1, digits=[2], variation=dg.NO_VARIATION, rotation=np.pi / 2)
    np.testing.assert_allclose(b.x[0, :, 0], -a.x[0, :, 1], atol=1e-12)
    np.testing.assert_allclose(b.x[0, :, 1], a.x[0, :, 0], atol=1e-12)


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="digit must be an integer 0-9"):
        dg.digit_strokes(10)
    with pytest.raises(TypeError, match="digit must be an integer"):
        dg.digit_strokes("3")
    with pytest.raises(ValueError, match="n_per_digit"):
        dg.digit_demos(0)
    with pytest.raises(TypeError, match="variation must be a Variation"):
        dg.digit_demos(1, variation=0.1)
    with pytest.raises(ValueError, match="rotation must be"):
        dg.digit_demos(1, digits=[1, 2], rotation=[0.0, 1.0, 2.0])
