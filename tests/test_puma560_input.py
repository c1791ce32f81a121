"""Bad input at the Puma 560's dynamics (issue #12, item 7): flags and velocity messages."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.robots import puma560 as P

Q = np.array([0.1, -0.4, 0.3, 0.2, -0.5, 0.6])


@pytest.mark.parametrize("flag", ["motor", "friction"])
@pytest.mark.parametrize("bad", [None, "yes", 1, 0.0])
def test_rne_flags_must_be_bools(flag, bad):
    with pytest.raises(TypeError, match=rf"{flag} must be True or False, got"):
        P.rne(Q, Q, Q, **{flag: bad})


@pytest.mark.parametrize("bad", [None, "yes", 1])
def test_inertia_motor_flag_must_be_a_bool(bad):
    with pytest.raises(TypeError, match="motor must be True or False"):
        P.inertia(Q, motor=bad)


def test_numpy_bools_are_fine_and_change_the_result():
    M1 = P.inertia(Q, motor=np.bool_(True))
    M0 = P.inertia(Q, motor=False)
    np.testing.assert_allclose(np.diag(M1 - M0), P.PUMA560.G**2 * P.PUMA560.Jm, rtol=1e-12)
    assert not np.allclose(P.rne(Q, Q, Q, friction=True), P.rne(Q, Q, Q, friction=False))


def test_messages_name_velocities_and_accelerations():
    with pytest.raises(
        ValueError, match=r"qd must have shape \(\.\.\., 6\) \(one velocity per joint\)"
    ):
        P.rne(Q, np.zeros(5), Q)
    with pytest.raises(ValueError, match=r"one acceleration per joint"):
        P.rne(Q, Q, np.zeros(7))
    with pytest.raises(ValueError, match=r"one angle per joint"):
        P.rne(np.zeros(4), Q, Q)
    with pytest.raises(TypeError, match="qd must be an array of joint velocities"):
        P.friction("fast")
    with pytest.raises(TypeError, match="q must be an array of joint angles"):
        P.coriolis(object(), Q)
    with pytest.raises(ValueError, match="qd contains NaN or inf"):
        P.coriolis(Q, [0, 0, np.nan, 0, 0, 0])
