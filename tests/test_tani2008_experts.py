"""Chapter 06's experiment (Tani, Nishimoto & Paine 2008, exp. 2) and its world judges."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.config import rng
from seqbook.experiments import check_declared
from seqbook.experiments import tani2008_experts as E
from seqbook.loop import FunctionAgent, blend, run, tutor_agent
from seqbook.loop import judge_cycles as jc
from seqbook.robots import humanoid as hum
from seqbook.tasks.positions import object_positions


@pytest.fixture(scope="module")
def result():
    return E.run("quick", seed=0, progress=False)


def test_quick_run_declares_its_metrics_and_claims(result):
    check_declared(E, result)
    M = result.metrics
    for k in ("task_success_train", "task_success_test", "batch_task_success"):
        assert len(M[k]) == 3 and all(0.0 <= v <= 1.0 for v in M[k])
    assert len(M["session_success"]) == 3 and len(M["blended_success"]) == 2
    assert [s["sigma2"] for s in M["sigma_sweep"]] == list(E.SIGMA_SWEEP)
    assert 1 <= M["n_active_experts"] <= E.N_EXPERTS
    assert 0.0 < M["primitive_gate_purity"] <= 1.0
    # quick runs are too short for tasks 2 and 3; task 1 fits (the full runs: tutor_runs below)
    assert M["teacher_success"] >= 1 / 3 - 1e-9
    # and quick trains long enough that the robot itself does task 1 in the world
    assert M["task_success_train"][0] > 0 and M["session_success"][-1][0] > 0
    A = result.arrays
    assert A["final_gates"].shape[-1] == E.N_EXPERTS
    np.testing.assert_allclose(A["final_gates"].sum(-1), 1.0)
    assert A["vel_teach"].shape[0] == 3 and A["vel_robot"].shape[0] == 3
    for c in result.claims:
        assert c["source"] and c["criterion"] and isinstance(c["holds"], bool)


def test_the_trained_model_is_rebuilt_from_the_result(result):
    m = E.trained_model(result)
    for k, v in m.params.items():
        np.testing.assert_array_equal(v, result.arrays[f"net_{k}"])


# ----------------------------------------------------------------------------- judges
@pytest.fixture(scope="module")
def tutor_runs():
    _, xy = object_positions("tani2008_exp2", ["0", "7"])
    out = {}
    for task in E.TASKS:
        agent, world = tutor_agent(task, 2, rng(5), object_xy=xy)
        out[task] = run(agent, world, E.T_STEPS)
    return out


def test_the_tutor_passes_every_judge(tutor_runs):
    for task, ep in tutor_runs.items():
        assert jc.task_success(ep, task).all(), jc.task_report(ep, task)
    assert jc.lift_cycles(tutor_runs["lift_3x"]).tolist() == [3, 3]
    assert jc.alternations(tutor_runs["alternate_touch_8x"]).tolist() == [8, 8]
    assert E.hand_cycles(tutor_runs["lift_3x"]).tolist() == [3, 3]
    assert E.hand_cycles(tutor_runs["touch_both"]).tolist() == [0, 0]


def test_each_judge_fails_a_broken_performance():
    # two lifts instead of three; the same hand touching twice in a row; a drop in the air
    two = ["approach", "grasp"] + ["lift", "put_down"] * 2 + ["release", "home"]
    agent, world = tutor_agent(two, 1, rng(1))
    ep = run(agent, world, E.T_STEPS)
    assert jc.lift_cycles(ep).tolist() == [2] and not jc.task_success(ep, "lift_3x")[0]
    same = ["hover"] + ["touch_left", "touch_left", "touch_right"] * 3 + ["home"]
    agent, world = tutor_agent(same, 1, rng(1))
    ep = run(agent, world, 200)
    assert jc.alternations(ep)[0] < 8 and not jc.task_success(ep, "alternate_touch_8x")[0]
    drop = ["approach", "grasp", "lift", "release", "home"]
    agent, world = tutor_agent(drop, 1, rng(1))
    ep = run(agent, world, 80)
    assert jc.dropped(ep)[0]
    # standing still at home: nothing grasped, touched or lifted
    still = FunctionAgent(lambda s: np.tile(hum.HOME, (len(s), 1)))
    ep = run(still, hum.HumanoidWorld(1), 30)
    assert not any(jc.task_success(ep, t)[0] for t in E.TASKS)
    with pytest.raises(ValueError, match="no judge"):
        jc.task_report(ep, "clap_3x")


def test_analysis_helpers_can_fail():
    labels = np.repeat(np.arange(4), 10)[None]  # 4 primitives of 10 steps
    task = np.zeros(1, int)
    one_each = np.eye(4)[labels]  # a gate per primitive
    assert E.primitive_purity(one_each, labels, task) == 1.0
    noise = np.eye(4)[np.random.default_rng(0).integers(0, 4, labels.shape)]
    assert E.primitive_purity(noise, labels, task) < 0.7
    assert E.active_experts(one_each) == 4
    assert E.active_experts(np.eye(4)[np.zeros_like(labels)]) == 1


def test_gate_overhang_counts_the_steps_a_gate_stays_into_a_segment():
    labels = np.repeat(np.arange(4), 10)  # segments start at 0, 10, 20, 30
    on_time = np.eye(4)[labels][None]
    assert E.gate_overhang(on_time, labels, 2).tolist() == [0]
    late = np.eye(4)[np.r_[labels[:20], np.full(6, 1), labels[26:]]][None]  # gate 1 until step 25
    assert E.gate_overhang(np.concatenate([on_time, late]), labels, 2).tolist() == [0, 6]
    never = np.eye(4)[np.minimum(labels, 1)][None]  # gate 1 from step 10 to the end
    assert E.gate_overhang(never, labels, 2).tolist() == [20]
    with pytest.raises(ValueError, match="segment"):
        E.gate_overhang(on_time, labels, 7)


def test_claims_do_not_hold_when_an_ingredient_is_broken(result):
    """Rebuild the claims from metrics with one ingredient broken: that claim fails."""
    from seqbook.experiments import Result

    def claims_with(**changes):
        res = Result(metrics={**result.metrics, **changes})
        E._add_claims(res)
        return {c["id"]: c["holds"] for c in res.claims}

    good = {
        "task_success_train": [1.0, 1.0, 1.0],
        "task_success_test": [1.0, 1.0, 1.0],
        "batch_task_success": [1.0, 0.0, 0.0],
        "n_active_experts": 7,
        "primitive_gate_purity": 0.9,
        "pantomime_cycles_task2": 3,
        "frozen_vision_cycles_task2": 0,
        "sigma_sweep": [
            {"sigma2": s, "gate_entropy": e, "success": 1.0}
            for s, e in zip(E.SIGMA_SWEEP, (0.1, 0.2, 0.3))
        ],
    }
    assert all(claims_with(**good).values())
    broken = {
        "all_tasks_after_session3": {"task_success_train": [1.0, 0.5, 1.0]},
        "development_beats_batch": {"batch_task_success": [1.0, 0.9, 0.9]},  # within the margin
        "batch_fails_tasks_2_3": {"batch_task_success": [1.0, 0.9, 0.0]},
        "several_experts_active": {"n_active_experts": 1},
        "gates_follow_primitives": {"primitive_gate_purity": 0.4},
        "pantomime_reproduces_cycles": {"pantomime_cycles_task2": 1},
        "frozen_vision_freezes": {"frozen_vision_cycles_task2": 3},
    }
    for cid, change in broken.items():
        assert not claims_with(**{**good, **change})[cid], cid


def test_pantomime_hooks_cut_vision_and_take_the_object_away(result):
    m = E.trained_model(result)
    ep = E.pantomime(m, T=40)
    pos = np.asarray(ep.world["obj_pos"])[0]
    np.testing.assert_allclose(pos[-1, :2], E.AWAY_XY)  # out of reach from step 1
    x = np.asarray(ep.agent["state.x_used"])[0]  # what the model read: its own vision after 0
    np.testing.assert_allclose(x[0, :2], ep.sensation[0, 0, :2])
    assert not np.allclose(x[5:, :2], ep.sensation[0, 5:-1, :2])
    ep_f = E.pantomime(m, frozen=True, T=40)
    frozen = np.asarray(ep_f.sensation)[0, 1:-1, :2]
    np.testing.assert_allclose(frozen, np.broadcast_to(E.centre_vision(), frozen.shape))


def test_registered_and_the_exercise_checks_judge():
    from seqbook.exercises import check
    from seqbook.experiments import EXPERIMENTS
    from seqbook.nn.experts import gates_from_errors

    assert "tani2008_experts" in EXPERIMENTS
    assert EXPERIMENTS.index("tani2008_experts") == EXPERIMENTS.index("tani2008_goals") + 1
    from seqbook.exercises import ch06

    right = gates_from_errors(ch06.ERRORS_061, ch06.SIGMA2_061)[1]
    assert check("06.1", right, quiet=True).ok
    wrong = check("06.1", gates_from_errors(ch06.ERRORS_061, ch06.SIGMA2_061)[3], quiet=True)
    assert not wrong.ok and "count from 0" in str(wrong)
    assert check("06.2", 0.001 / (2 * np.log(9)), quiet=True).ok
    assert not check("06.2", 1e-3, quiet=True).ok
    assert check("06.5", None, quiet=True).status == "not attempted"


def test_touch_gaps_are_the_worlds_touches(tutor_runs):
    ep = tutor_runs["alternate_touch_8x"]
    q = np.concatenate([ep.world["head"], ep.world["q"]], -1)
    gap = E.touch_gaps(q, ep.world["obj_pos"])
    assert gap.shape == q.shape[:2] + (2,) and gap.min() < 0  # the tutor presses in
    tol = hum.HumanoidWorld(1).p.touch_tol
    for k, name in enumerate(("touch_left", "touch_right")):
        np.testing.assert_array_equal(gap[:, 1:, k] <= tol, np.asarray(ep.events[name]))


def test_grasp_window_miss_reads_the_world(tutor_runs):
    ep = tutor_runs["touch_both"]
    q = np.concatenate([ep.world["head"], ep.world["q"]], -1)
    obj = np.asarray(ep.world["obj_pos"])
    np.testing.assert_array_equal(E.grasp_window_miss(q, obj), 0.0)  # the tutor grasps
    gap, rel = E.hand_face_gaps(q, obj)
    assert gap.shape == q.shape[:2] + (2,) and gap.min() < 0  # pressed into the faces
    far = obj.copy()
    far[..., 0] += 0.1  # the box 10 cm further away: never within the faces along x
    assert (E.grasp_window_miss(q, far) > 0.05).all()


def test_one_step_hand_errors_compare_with_staying_put(tutor_runs):
    s = tutor_runs["lift_3x"].sensation
    out = E.one_step_hand_errors(E.make_model(0), s)
    hands = hum.fk_hands(hum.unscale_joints(s)[..., 2:])
    copy = np.linalg.norm(hands[:, :-1] - hands[:, 1:], axis=-1).max(-1).mean()
    assert np.isclose(out["copy"], copy) and copy > 0.001
    assert out["best_expert"] <= out["gated"] + 1e-12
    assert out["gated"] > out["copy"]  # an untrained network predicts worse than staying put


def test_the_trainings_are_one_sweep_whose_result_does_not_depend_on_workers(result, tmp_path):
    """Two loky workers and a cache give the in-process run's result bit for bit; a second run
    over the cache loads the five trainings instead of training them again."""
    tasks = E.training_tasks("paper", 0)
    assert [t["training"] for t in tasks] == list(E.TRAININGS) and len(tasks) == 5
    with pytest.raises(ValueError, match="training must be one of"):
        E.train_model("online", "quick", 0)
    swept = E.run("quick", seed=0, progress=False, jobs=2, cache_dir=tmp_path)
    assert len(list(tmp_path.glob("*.npz"))) == len(E.TRAININGS)
    for k in ("history_low", "history_high", "final_gates", "final_q", "batch_ok", "net_code0"):
        np.testing.assert_array_equal(swept.arrays[k], result.arrays[k])
    drop = {"seconds"}
    same = {k: v for k, v in swept.metrics.items() if k not in drop}
    assert same == {k: v for k, v in result.metrics.items() if k not in drop}
    again = E.run("quick", seed=0, progress=False, cache_dir=tmp_path)
    np.testing.assert_array_equal(  # loaded: the trainings' own clocks are the stored ones
        again.arrays["train_cpu_seconds"], swept.arrays["train_cpu_seconds"]
    )


def test_the_correcting_tutor_pulls_the_arms_back_to_its_plan():
    """Blended with a robot that holds its arms at home, the correcting tutor (gain 1) keeps the
    arms nearer its plan than the open-loop plan (gain 0) does; gain 0 is the plain tutor."""
    _, xy = object_positions("tani2008_exp2", ["0", "3"])
    still = FunctionAgent(lambda s: np.tile(hum.HOME, (len(s), 1)))
    gaps, cmds = {}, {}
    for gain in (0.0, 1.0):
        tutor, world = tutor_agent("touch_both", 2, rng(3), object_xy=xy)
        ep = run(blend(still, E.CorrectingTutor(tutor, gain), 0.5), world, 60)
        plan = np.asarray(ep.agent["b.targets"]) if gain == 0 else None
        cmds[gain] = ep.commands
        # where the tutor's own plan had the arms (its uncorrected targets, replayed alone)
        ref, w2 = tutor_agent("touch_both", 2, rng(3), object_xy=xy)
        alone = run(ref, w2, 60).commands
        gaps[gain] = np.abs(np.asarray(ep.world["q"])[:, 1:] - alone).mean()
        if plan is not None:
            np.testing.assert_allclose(plan, alone)  # gain 0: the open-loop plan itself
    assert gaps[1.0] < 0.8 * gaps[0.0], gaps  # measured 0.111 against 0.156 rad
    # the correction reads the world: it changes the command only where the arms lag
    assert not np.allclose(cmds[0.0], cmds[1.0])


def test_gate_replay_runs_the_experts_under_recorded_gates(tutor_runs):
    m = E.make_model(0)
    ep = tutor_runs["touch_both"]
    g = m.lower.errors(ep.sensation)["gates"]
    agent = E.GateReplay(m.lower, g)
    out = run(agent, hum.HumanoidWorld(2, object_xy=np.asarray(ep.world["obj_pos"])[:, 0, :2]), 5)
    assert out.commands.shape == (2, 5, 8)
    with pytest.raises(ValueError, match="gate records"):
        run(E.GateReplay(m.lower, g[:1]), hum.HumanoidWorld(2), 2)


def test_the_teaching_sessions_use_the_tutors_timing(monkeypatch):
    """With ``TUTOR_TIMING`` 0 every demonstration of a task keeps the same rhythm (the same
    primitive labels step by step at all six positions); with the library's 0.1 they differ."""

    def labels(timing):
        monkeypatch.setattr(E, "TUTOR_TIMING", timing)
        d = E.teaching_session(None, 7, T=40)
        return [d["labels"][d["task"] == k] for k in range(len(E.TASKS))]

    for lab in labels(0.0):
        assert (lab == lab[:1]).all()
    assert any(not (lab == lab[:1]).all() for lab in labels(0.1))


def test_lift_peaks_and_replayed_vision_read_the_world(tutor_runs):
    """The tutor's lifts peak about 57 mm above the box's rest in every cycle; a robot that sees
    a replayed vision record sees that record, not the world."""
    ep = tutor_runs["lift_3x"]
    z0 = np.asarray(ep.world["obj_pos"])[:, 0, 2]
    peaks = E.lift_peaks(ep.world["hands"], z0)
    assert peaks.shape == (2, 3) and (peaks > 0.045).all() and (peaks < 0.07).all(), peaks
    flat = np.broadcast_to(np.asarray(ep.world["hands"])[:, :1], np.shape(ep.world["hands"]))
    assert (E.lift_peaks(flat, z0) < 0.045).all()  # hands that stay put never lift
    with pytest.raises(ValueError, match="before the third cycle"):
        E.lift_peaks(np.asarray(ep.world["hands"])[:, :40], z0)
    vis = np.full((2, 10, 2), 0.25)
    seen = []
    spy = FunctionAgent(lambda s: (seen.append(s[:, :2].copy()), np.tile(hum.HOME, (len(s), 1)))[1])
    run(spy, hum.HumanoidWorld(2), 4, hooks=[E.ReplayVision(vis)])
    assert not np.allclose(seen[0], 0.25)  # step 0: the world's own vision
    np.testing.assert_array_equal(np.concatenate(seen[1:]), 0.25)
    with pytest.raises(ValueError, match="rows of values for B=3"):
        run(spy, hum.HumanoidWorld(3), 3, hooks=[E.ReplayVision(vis)])


def test_lift_amplitudes_separate_the_levels(tutor_runs):
    ep = tutor_runs["lift_3x"]
    data = {
        "sense": ep.sensation,
        "task": np.ones(2, int),
        "obj_pos": np.asarray(ep.world["obj_pos"]),
    }
    out = E.lift_amplitudes(E.make_model(0), data)
    keys = {"data", "teacher_forced", "closed_loop", "robot", "robot_data_vision", "robot_box"}
    assert set(out) == keys and all(v.shape == (2,) for v in out.values())
    assert (out["data"] > 0.045).all()  # the tutor's lifts
    assert (out["robot_box"] < 0.01).all()  # an untrained robot lifts nothing


def test_sessions_2_3_relearn_with_half_the_vision_fed_back(monkeypatch):
    """Session 1 (and the batch baseline) train with the data's vision; sessions 2-3 with the
    head angles half the network's own prediction (``TRAIN_MIX_BLENDED``)."""
    seen = []
    real = E.train_levels

    def spy(model, sense, task, el, eh, **kw):
        seen.append(np.asarray(kw["mix"]).copy())
        return real(model, sense, task, el, eh, **kw)

    monkeypatch.setattr(E, "train_levels", spy)
    tiny = {**E.SCALES["quick"], "low": (2, 1, 1), "high": (2, 1, 1)}  # only the mixes matter
    monkeypatch.setitem(E.SCALES, "quick", tiny)
    E.train_model("developmental", "quick", 0)
    E.train_model("batch", "quick", 0)
    assert len(seen) == 4
    for k, want in enumerate([E.TRAIN_MIX, E.TRAIN_MIX_BLENDED, E.TRAIN_MIX_BLENDED, E.TRAIN_MIX]):
        np.testing.assert_array_equal(seen[k], want)
    assert not np.array_equal(E.TRAIN_MIX, E.TRAIN_MIX_BLENDED)
    np.testing.assert_array_equal(E.TRAIN_MIX_BLENDED[:2], 0.5)  # vision half fed back
