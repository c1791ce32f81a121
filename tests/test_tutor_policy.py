"""The tutor as a step-wise agent, its plan, and the primitive registry."""

from __future__ import annotations

from dataclasses import fields

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.robots import humanoid as H
from seqbook.tasks import tutor

CASES = (
    ("lift", "box", 3),
    ("alternate_touch_8x", "box", 2),
    ("ball_roll", "ball", 2),
    ("put_left", "box", 2),
)


def _step_by_step(plan, n_steps=None):
    world = plan.make_world()
    policy = tutor.TutorPolicy(plan)
    policy.reset(world)
    sense, targets, events = [], [], []
    for t in range(plan.T if n_steps is None else n_steps):
        s = world.sense()
        q = policy.act(t, s)
        sense.append(s)
        targets.append(q.copy())
        events.append(world.step(q))
    return world, np.stack(sense, 1), np.stack(targets, 1), events


@pytest.mark.parametrize("task, obj, n", CASES)
def test_stepping_the_policy_gives_exactly_the_demonstrations(task, obj, n):
    d = tutor.demonstrations(task, n, rng(21), obj=obj)
    plan = tutor.plan_demonstrations(task, n, rng(21), obj=obj)
    world, sense, targets, events = _step_by_step(plan)
    assert np.array_equal(sense, d.sense)
    assert np.array_equal(targets, d.targets)
    for e in H.EVENTS:
        assert np.array_equal(np.stack([ev[e] for ev in events], 1), d.events[e]), e
    for k, v in world.state().items():
        assert np.array_equal(v, d.final[k]), k


def test_after_the_plan_the_tutor_holds_its_posture():
    plan = tutor.plan_demonstrations("lift", 2, rng(1))
    world, _, targets, _ = _step_by_step(plan, plan.T + 5)
    for b in range(2):
        last = plan.lengths[b] - 2  # the last step of the last segment
        np.testing.assert_array_equal(
            targets[b, last:], np.broadcast_to(targets[b, last], targets[b, last:].shape)
        )
    assert world.held.all()


def test_the_tutor_adapts_to_a_displaced_object():
    # two identical demonstrations; in the second the object is moved 12 mm to the left
    plan = tutor.plan_demonstrations("lift", 2, rng(2), object_sigma=0.0, timing=0.0, noise=0.0)
    world = plan.make_world()
    policy = tutor.TutorPolicy(plan)
    policy.reset(world)
    grasp_start = plan.starts[:, 1].min()
    for t in range(plan.T):
        if t == grasp_start - 3:  # during the approach, out of sight of the plan made at t=0
            world.displace_object([0.0, 0.012], worlds=1)
        world.step(policy.act(t, world.sense()))
    assert world.held.all()
    assert world.obj_pos[1, 1] - world.obj_pos[0, 1] == pytest.approx(0.012, abs=0.004)
    assert (world.obj_pos[:, 2] > 0.25 + 0.05).all()
    # replaying the undisturbed targets (open loop) misses the displaced object
    d = tutor.run_tutor(plan)
    blind = H.HumanoidWorld(1)
    for t in range(plan.T):
        if t == grasp_start - 3:
            blind.displace_object([0.0, 0.012])
        blind.step(d.targets[0, t])
    assert not blind.held[0]


def test_policy_attributes_and_repr():
    plan = tutor.plan_demonstrations("touch_both", 2, rng(3))
    pol = tutor.TutorPolicy(plan)
    assert pol.B == 2 and "touch_both" not in repr(pol) and "approach-grasp" in repr(pol)
    world = plan.make_world()
    pol.reset(world)
    q = pol.act(0, world.sense())
    assert q.shape == (2, 8) and pol.cart.shape == (2, 2, 3) and pol.ik_error.shape == (2,)
    assert pol.label.tolist() == [0, 0] and not pol.done.any()
    np.testing.assert_allclose(H.fk_hands(q), pol.cart, atol=2e-3)


def test_policy_bad_use():
    plan = tutor.plan_demonstrations("lift", 2, rng(0))
    pol = tutor.TutorPolicy(plan)
    with pytest.raises(RuntimeError, match="reset"):
        pol.act(0)
    with pytest.raises(ValueError, match="B=3"):
        pol.reset(H.HumanoidWorld(3))
    with pytest.raises(TypeError, match="HumanoidWorld"):
        pol.reset("world")
    pol.reset(plan.make_world())
    with pytest.raises(ValueError, match=r"act\(t=4\) after 0 steps"):
        pol.act(4)
    with pytest.raises(ValueError, match="sensation must have shape"):
        pol.act(0, np.zeros((3, 10)))
    with pytest.raises(TypeError, match="DemoPlan"):
        tutor.TutorPolicy("lift")
    with pytest.raises(ValueError, match="ik_iter"):
        tutor.TutorPolicy(plan, ik_iter=0)


def test_demonstrate_slices_every_field_of_demonstrations():
    d1 = tutor.demonstrate("lift", rng(4), obj="ball")
    dB = tutor.demonstrations("lift", 1, rng(4), obj="ball")
    T = int(dB.lengths[0])
    for f in fields(tutor.Demos):
        a, b = getattr(d1, f.name), getattr(dB, f.name)
        if f.metadata["axis"] == "step":
            if isinstance(b, dict):
                for k in b:
                    assert np.array_equal(a[k], b[k][0, :T])
            else:
                assert np.array_equal(a, b[0, :T]), f.name
        elif f.metadata["axis"] == "demo":
            assert np.array_equal(a, b[0])
        elif isinstance(b, dict):
            assert all(np.array_equal(a[k], b[k]) for k in b)
        else:
            assert np.array_equal(a, b), f.name


# ------------------------------------------------------------------ the registry
def test_registry_table_and_names_agree():
    assert tutor.PRIMITIVES == tuple(tutor._REGISTRY)
    doc = tutor.primitive.__doc__
    for name, spec in tutor._REGISTRY.items():
        assert f"\n    {name} " in doc, name
        p = tutor.primitive(name)
        assert p.name == name and len(p.segments) >= 1
        for key, default in spec.params.items():
            assert f"{key}=" in doc
            if not isinstance(default, str):
                with pytest.raises(ValueError, match=f"{name}: {key} must be finite"):
                    tutor.primitive(name, **{key: np.inf})


def test_registering_a_name_twice_is_refused():
    with pytest.raises(ValueError, match="registered twice"):
        tutor._register("lift", "again")(lambda prm, seg: ())


def test_primitive_parameters_and_speed():
    assert tutor.primitive("lift", speed=2.0).segments[0].duration == 0.5
    with pytest.raises(ValueError, match="speed must be > 0"):
        tutor.primitive("lift", speed=0)
    with pytest.raises(ValueError, match="pusher must be 'left' or 'right'"):
        tutor.primitive("ball_ready", pusher="middle")
    d = tutor.demonstrations([("move_left", {"distance": 0.05})], 1, rng(0), timing=0.0)
    assert d.labels.max() == 0
