"""Tests for seqbook.robots.puma560 against the toolbox's reference values and identities."""

import numpy as np
import pytest

from seqbook.robots import puma560 as P

R_QN = np.array([[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]])


def _random_q(rng, n):
    lo, hi = P.QLIM[:, 0], P.QLIM[:, 1]
    return lo + (hi - lo) * rng.random((n, 6))


def test_fkine_reference_values_with_pedestal():
    # the toolbox's reference values imply d1 = 0.67183 (z = 0.67183 + 0.4318 at qz)
    T = P.fkine(P.qz)
    np.testing.assert_allclose(T[:3, :3], np.eye(3), atol=1e-4)
    np.testing.assert_allclose(T[:3, 3], [0.4521, -0.15005, 1.10363], atol=1e-4)
    T = P.fkine(P.qn)
    np.testing.assert_allclose(T[:3, :3], R_QN, atol=1e-4)
    np.testing.assert_allclose(T[:3, 3], [0.596303, -0.15005, 0.657476], atol=1e-4)
    np.testing.assert_allclose(T[3], [0, 0, 0, 1], atol=0)


def test_no_pedestal_model_is_shifted_by_d1():
    m0 = P.Puma560(pedestal=False)
    q = _random_q(np.random.default_rng(1), 20)
    diff = P.fkine(q)[..., :3, 3] - m0.fkine(q)[..., :3, 3]
    np.testing.assert_allclose(diff, np.broadcast_to([0, 0, P.PEDESTAL], diff.shape), atol=1e-12)
    np.testing.assert_allclose(P.fkine(q)[..., :3, :3], m0.fkine(q)[..., :3, :3], atol=1e-12)


def test_link_frames_shape_and_rotations():
    q = _random_q(np.random.default_rng(2), 5).reshape(5, 1, 6)
    T = P.link_frames(q)
    assert T.shape == (5, 1, 7, 4, 4)
    np.testing.assert_allclose(T[..., 0, :, :], np.broadcast_to(np.eye(4), (5, 1, 4, 4)))
    R = T[..., :3, :3]
    np.testing.assert_allclose(
        R @ np.swapaxes(R, -1, -2), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(T[..., 6, :, :], P.fkine(q), atol=0)


def test_segments_contract():
    rng = np.random.default_rng(3)
    q = _random_q(rng, 7)
    S = P.segments(q)
    assert S.shape == (7, len(P.SEGMENT_RADII), 2, 3)
    assert len(P.SEGMENT_NAMES) == len(P.SEGMENT_RADII)
    assert np.all(P.SEGMENT_RADII > 0)
    lengths = np.linalg.norm(S[..., 1, :] - S[..., 0, :], axis=-1)
    expected = [P.PEDESTAL, 0.15005, 0.4318, 0.0203, 0.4318, P.HAND_LENGTH]
    np.testing.assert_allclose(lengths, np.broadcast_to(expected, lengths.shape), atol=1e-12)
    # a connected chain from the floor to the wrist centre, then the hand
    np.testing.assert_allclose(S[:, 1:, 0], S[:, :-1, 1], atol=1e-12)
    np.testing.assert_allclose(S[:, 0, 0], np.zeros((7, 3)), atol=1e-12)
    np.testing.assert_allclose(S[:, 5, 0], P.fkine(q)[:, :3, 3], atol=1e-12)


def test_bad_joint_vectors():
    with pytest.raises(ValueError, match="shape"):
        P.fkine(np.zeros(5))
    with pytest.raises(ValueError, match="joint 2"):
        P.fkine([0, np.nan, 0, 0, 0, 0])
    q = P.qz.copy()
    q[2] = np.deg2rad(60)
    with pytest.raises(ValueError, match=r"joint 3 = 60 deg .*\[-225, 45\]"):
        P.check_joints(q)
    with pytest.raises(TypeError):
        P.Puma560(pedestal="yes")
    for pose in (P.qz, P.qr, P.qs, P.qn):
        P.check_joints(pose)
