"""The objects-scene tutors in seqbook.tasks: the old path, the rng, the step-wise agent."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.robots import mobile_objects as mo
from seqbook.robots.mobile_objects import (
    BEHAVIOURS,
    PLACES,
    ObjectsScene,
    ObjectsWorld,
    run_objects,
)
from seqbook.tasks import objects as T

SCENE = ObjectsScene()
STEPS = 160


def test_the_old_import_path_finds_the_moved_tutor():
    from seqbook.robots.mobile_objects import tutor

    assert tutor is T.tutor and mo.tutor is T.tutor
    with pytest.raises(AttributeError, match="no attribute 'tutr'"):
        mo.tutr  # noqa: B018


@pytest.mark.parametrize("seed", [0, 1])
@pytest.mark.parametrize("behaviour", BEHAVIOURS)
def test_varied_demonstrations_still_succeed(seed, behaviour):
    g = np.random.default_rng(seed)
    for place in PLACES:
        pose, objects = T.varied_start(g, SCENE)
        ep = run_objects(
            T.tutor(behaviour, place, SCENE, rng=g), STEPS, SCENE, pose, objects=objects
        )
        colour = SCENE.colours[PLACES.index(place)]
        done = {"point": "pointed", "push": "pushed", "hit": "struck"}[behaviour]
        ev = ep["events"]
        assert ev[done] == {colour}, (behaviour, place, ev)
        for other in set(("pointed", "pushed", "struck")) - {done}:
            assert not ev[other], (behaviour, place, other, ev)


def test_the_rng_varies_the_demonstrations_and_none_is_the_fixed_tutor():
    a = run_objects(T.tutor("push", "centre", rng=np.random.default_rng(3)), 120)
    b = run_objects(T.tutor("push", "centre", rng=np.random.default_rng(3)), 120)
    c = run_objects(T.tutor("push", "centre", rng=np.random.default_rng(4)), 120)
    fixed = run_objects(T.tutor("push", "centre"), 120)
    explicit = run_objects(T.ObjectsTutor("push", "centre", params=T.TutorParams()), 120)
    assert np.array_equal(a["commands"], b["commands"])
    assert not np.array_equal(a["commands"], c["commands"])
    assert not np.array_equal(a["commands"], fixed["commands"])
    assert np.array_equal(fixed["commands"], explicit["commands"])
    p0 = T.TutorParams.varied(np.random.default_rng(0), spread=0.0)
    assert p0 == T.TutorParams()


def test_varied_start_stays_small_and_in_place():
    g = np.random.default_rng(7)
    poses, objs = zip(*(T.varied_start(g) for _ in range(50)), strict=True)
    dp = np.array(poses) - SCENE.home
    do = np.array(objs) - SCENE.object_positions()
    assert (
        np.abs(dp[:, :2]).max() <= 0.02 + 1e-12 and np.abs(dp[:, 2]).max() <= np.deg2rad(6) + 1e-12
    )
    assert np.abs(do).max() <= 0.02 + 1e-12 and do.std() > 0.005


def test_the_step_wise_agent_equals_the_controller():
    ref = run_objects(T.tutor("hit", "left"), STEPS)
    tut = T.tutor("hit", "left")
    world = ObjectsWorld()
    tut.reset(world)
    cmds = []
    for t in range(STEPS):
        c = tut.act(t, world.observe()[None])
        assert c.shape == (1, 3)
        world.step(c[0])
        cmds.append(c[0])
    assert np.array_equal(np.array(cmds), ref["commands"])
    assert "phase='done'" in repr(tut)


def test_bad_input():
    with pytest.raises(ValueError, match="unknown behaviour"):
        T.tutor("kick", "left")
    with pytest.raises(ValueError, match="unknown object 'purple'"):
        T.tutor("point", "purple")
    with pytest.raises(ValueError, match="not both"):
        T.ObjectsTutor("point", "left", rng=np.random.default_rng(0), params=T.TutorParams())
    with pytest.raises(TypeError, match="rng must be a numpy.random.Generator"):
        T.TutorParams.varied(0)
    with pytest.raises(TypeError, match="rng"):
        T.varied_start(None)
    with pytest.raises(ValueError, match="object_sigma"):
        T.varied_start(np.random.default_rng(0), object_sigma=-1.0)
    tut = T.tutor("point", "left")
    with pytest.raises(RuntimeError, match="reset"):
        tut.act(0)
    tut.reset(ObjectsWorld())
    with pytest.raises(ValueError, match=r"act\(t=3\) after 0 steps"):
        tut.act(3)
    with pytest.raises(ValueError, match=r"shape\s*\(3, 2\)"):
        ObjectsWorld(objects=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="overlap each other"):
        ObjectsWorld(objects=[[0.3, 0.5], [0.31, 0.5], [-0.3, 0.5]])
    with pytest.raises(ValueError, match="inside the arena"):
        ObjectsWorld(objects=[[0.3, 0.5], [0.0, 0.6], [5.0, 0.5]])


def test_the_objects_world_introduces_itself():
    assert repr(ObjectsWorld()) == (
        "ObjectsWorld(t=0, pose=(0.000, 0.000, 1.571), arm_angle=3.142, "
        "colours=('red', 'blue', 'green'))"
    )


def test_the_tutor_runs_in_the_closed_loop_runner():
    import seqbook.loop as L

    ref = run_objects(T.tutor("push", "right"), STEPS)
    ep = L.run(T.tutor("push", "right"), ObjectsWorld(), STEPS)
    np.testing.assert_array_equal(ep.commands[0], ref["commands"])
