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


# ----------------------------------------------------------------- chapter 09: the 18 sentences
def _sentences():
    from seqbook.tasks import language

    return [language.parse(s) for s in language.SENTENCES]


@pytest.fixture(scope="module")
def demos18():
    """One varied demonstration of each of the 18 sentences, by the chapter's gentler tutor."""
    prm = T.TutorParams(turn_gain=2.0, max_turn=1.0, push_speed=0.15)
    return T.demonstrations(_sentences(), 1, np.random.default_rng(0), n_steps=150, params=prm)


def test_the_tutor_carries_out_all_18_sentences_with_colour_and_place_synonyms(demos18):
    d = demos18
    assert d.perception.shape == (18, 151, 26) and d.commands.shape == (18, 150, 3)
    assert d.success.all(), [(b, t) for b, t, ok in zip(d.behaviour, d.target, d.success) if not ok]
    assert 0.0 <= d.perception.min() and d.perception.max() <= 1.0
    # a colour and its place are the same object: the same act is done to it
    for i, (b, t) in enumerate(_sentences()):
        colour = SCENE.colours[SCENE.object_index(t)]
        assert d.events[i][T.EVENT_OF[b]] == {colour}


def test_demonstrations_vary_and_repeat_with_the_rng():
    tasks = [("hit", "blue")]
    a = T.demonstrations(tasks, 3, np.random.default_rng(5), n_steps=40)
    b = T.demonstrations(tasks, 3, np.random.default_rng(5), n_steps=40)
    assert np.array_equal(a.observations, b.observations)
    starts = a.poses[:, 0]
    assert np.ptp(starts, axis=0).min() > 0  # three different start poses
    assert not np.array_equal(a.objects[0, 0], a.objects[1, 0])  # and object positions
    assert a.task.tolist() == [0, 0, 0] and a.B == 3


def _replay(commands):
    it = iter(commands)
    return lambda world: next(it)


def test_the_adapter_replays_a_demonstration():
    """Fed the tutor's own next perception, the adapter's commands redo the act in the world:
    the wheels are the next sensed wheel speeds, the arm rate reaches the next arm angle."""
    prm = T.TutorParams(turn_gain=2.0, max_turn=1.0)
    for behaviour, target in [("point", "green"), ("hit", "left")]:
        g = np.random.default_rng(3)
        pose, objects = T.varied_start(g)
        demo = run_objects(
            T.ObjectsTutor(behaviour, target, params=prm), STEPS, SCENE, pose, objects=objects
        )
        obs = demo["observations"]
        cmd = T.command_from_prediction(T.to_unit(obs[1:]), obs[:-1])
        np.testing.assert_allclose(cmd[:, :2], demo["commands"][:, :2], atol=1e-12)
        ep = run_objects(_replay(cmd), STEPS, SCENE, pose, objects=objects)
        assert T.succeeded(ep["events"], behaviour, target), ep["events"]
        # a broken adapter (the predicted arm angle dropped: arm rate 0) no longer does the act
        bad = cmd * np.array([1.0, 1.0, 0.0])
        ep = run_objects(_replay(bad), STEPS, SCENE, pose, objects=objects)
        assert not T.succeeded(ep["events"], behaviour, target)


def test_the_arm_servo_gain_and_its_soft_dead_band():
    sc = mo.ObjectsScene()
    lo, hi = mo.observation_bounds(sc)
    s = np.zeros((3, 26))
    s[:, 25] = 0.2
    phi_hat = 0.2 + np.array([0.005, 0.05, -0.3])  # a wobble, a small step, a swing
    y = np.full((3, 26), 0.5)
    y[:, 25] = (phi_hat - lo[25]) / (hi[25] - lo[25])
    err = phi_hat - 0.2
    one_step = T.command_from_prediction(y, s, sc)[:, 2]
    np.testing.assert_allclose(one_step, err / sc.robot.dt)
    np.testing.assert_allclose(T.command_from_prediction(y, s, sc, arm_gain=8.0)[:, 2], 8.0 * err)
    band = T.command_from_prediction(y, s, sc, arm_deadband=0.05)[:, 2]
    np.testing.assert_allclose(band, err / sc.robot.dt * err**2 / (err**2 + 0.05**2))
    assert abs(band[0]) < 0.01 * abs(one_step[0])  # the wobble hardly moves the arm
    assert abs(band[2]) > 0.95 * abs(one_step[2])  # the swing keeps its speed
    with pytest.raises(ValueError, match="arm_deadband"):
        T.command_from_prediction(y, s, sc, arm_deadband=-1.0)
    with pytest.raises(ValueError, match="arm_gain"):
        T.command_from_prediction(y, s, sc, arm_gain=np.nan)


def test_scaling_round_trip_and_bounds():
    g = np.random.default_rng(0)
    x = g.uniform(0, 1, (4, 26))
    np.testing.assert_allclose(T.to_unit(T.from_unit(x)), x, atol=1e-12)
    lo, hi = mo.observation_bounds()
    assert np.array_equal(
        T.to_unit(np.stack([lo - 1, hi + 1])), np.stack([np.zeros(26), np.ones(26)])
    )


def test_the_judge_wants_the_right_act_on_the_right_object_and_nothing_else():
    ev = {"pointed": set(), "pushed": {"red"}, "struck": set()}
    assert T.succeeded(ev, "push", "red") and T.succeeded(ev, "push", "left")
    assert not T.succeeded(ev, "push", "blue")  # the wrong object
    assert not T.succeeded(ev, "hit", "red")  # the wrong act
    assert not T.succeeded(dict(ev, struck={"red"}), "push", "red")  # and something else too
    assert not T.succeeded(dict(ev, pushed={"red", "blue"}), "push", "red")
    with pytest.raises(ValueError, match="unknown behaviour"):
        T.succeeded(ev, "kick", "red")
    with pytest.raises(ValueError, match="events must be"):
        T.succeeded({"pushed": set()}, "push", "red")


def test_bad_demonstration_input():
    g = np.random.default_rng(0)
    with pytest.raises(ValueError, match="unknown behaviour"):
        T.demonstrations([("kick", "red")], 1, g)
    with pytest.raises(ValueError, match="unknown object"):
        T.demonstrations([("push", "purple")], 1, g)
    with pytest.raises(ValueError, match="pair"):
        T.demonstrations([("push",)], 1, g)
    with pytest.raises(ValueError, match="at least one"):
        T.demonstrations([], 1, g)
    with pytest.raises(TypeError, match="base must be TutorParams"):
        T.TutorParams.varied(g, base=3)
    with pytest.raises(ValueError, match="shape"):
        T.command_from_prediction(np.zeros((2, 26)), np.zeros((3, 26)))


@pytest.mark.parametrize("behaviour", BEHAVIOURS)
def test_the_tutor_takes_over_from_wherever_another_controller_left_the_robot(behaviour):
    """After random commands for k steps the tutor finishes the behaviour on its target."""
    g = np.random.default_rng(5)
    phases = set()
    for place in PLACES:
        for k in (15, 45):
            pose, objects = T.varied_start(g, SCENE)
            tut = T.ObjectsTutor(behaviour, place, SCENE, rng=g)
            wild = g.uniform([-0.2, -0.2, -2.0], [0.2, 0.2, 2.0], (k, 3))
            step = {"t": 0}

            def ctrl(w, wild=wild, tut=tut, step=step, k=k):
                t = step["t"]
                step["t"] += 1
                if t < k:
                    return tuple(wild[t])
                if t == k:
                    phases.add(tut.take_over(w))
                return tut(w)

            ep = run_objects(ctrl, k + 200, SCENE, pose, objects=objects)
            colour = SCENE.colours[PLACES.index(place)]
            done = {"point": "pointed", "push": "pushed", "hit": "struck"}[behaviour]
            assert colour in ep["events"][done], (behaviour, place, k, ep["events"])
    assert phases <= {"turn", "aim", "go", "raise", "reraise", "done"}
    with pytest.raises(TypeError, match="ObjectsWorld"):
        T.ObjectsTutor(behaviour, "left").take_over("world")


def test_take_over_reads_the_phase_from_the_world():
    home, centre = SCENE.home, SCENE.object_positions()[1]
    near = np.array([*(centre - 0.1 * (centre - home[:2]) / np.linalg.norm(centre - home[:2])),
                     home[2]])  # fmt: skip
    cases = [
        ("point", "centre", {}, "aim"),  # straight ahead
        ("point", "left", {}, "turn"),  # 35 degrees off, arm at rest
        ("point", "left", {"arm_angle": 0.0}, "aim"),  # arm already up: correct while holding
        ("push", "right", {}, "turn"),
        ("push", "centre", {}, "go"),
        ("hit", "centre", {}, "go"),  # far away
        ("hit", "centre", {"pose": near}, "raise"),  # within the stopping distance, arm at rest
        ("hit", "centre", {"pose": near, "arm_angle": 0.0}, "reraise"),  # arm below the raise
    ]
    for b, target, kw, want in cases:
        assert T.ObjectsTutor(b, target, SCENE).take_over(ObjectsWorld(SCENE, **kw)) == want, (
            b,
            target,
            kw,
        )


def test_drive_ramp_drives_while_turning_in_proportion_to_the_heading_error():
    """With ``drive_ramp`` a push or a hit already drives during its turn, at a speed that rises
    as the heading error falls (0 beyond the ramp, the full speed at ``aim_tol``); a point never
    drives; every act is still done."""
    base = T.TutorParams(turn_gain=2.0, max_turn=1.0, push_speed=0.15)
    ramp = T.TutorParams(turn_gain=2.0, max_turn=1.0, push_speed=0.15, drive_ramp=np.deg2rad(15))
    assert T.TutorParams.varied(np.random.default_rng(0), base=ramp).drive_ramp == ramp.drive_ramp
    pose = np.array([0.0, 0.0, np.deg2rad(40.0)])  # start 40° off the centre object
    for behaviour in BEHAVIOURS:
        old = run_objects(T.ObjectsTutor(behaviour, "centre", params=base), STEPS, SCENE, pose)
        new = run_objects(T.ObjectsTutor(behaviour, "centre", params=ramp), STEPS, SCENE, pose)
        assert T.succeeded(new["events"], behaviour, "centre"), (behaviour, new["events"])
        v_old = old["commands"][:, :2].mean(axis=1)
        new_v = new["commands"][:, :2].mean(axis=1)
        if behaviour == "point":
            np.testing.assert_array_equal(new["commands"], old["commands"])
            continue
        assert v_old[0] == 0.0 and new_v[0] == 0.0  # 40° off: beyond the ramp, turn on the spot
        onset_old = int(np.argmax(v_old > 0))
        onset_new = int(np.argmax(new_v > 0))
        assert onset_new < onset_old  # it starts driving before the turn has ended ...
        rise = new_v[onset_new:onset_old]
        assert np.all(np.diff(rise) >= -1e-12) and rise[0] < 0.5 * rise[-1]  # ... gently
