"""The numpy twin (mobile_batch) against the pymunk world (mobile).

Set-up of the closed-loop check: the default maze (corridors 0.3 m wide, three levels of
T-junctions), 200 random CTRNN navigators (8 sensors -> 5 neurons -> 2 wheels) started at home,
400 steps of 0.1 s (40 s, enough for about half of them to reach one of the 8 goals). The two
simulations use the same formulas; they differ only where the robot presses against two walls
at once (a corner): pymunk's iterative contact solver (warm-started, in its own contact order)
stops short of the exact solution that the twin computes, by well under 1 mm per event. Such
small differences can grow through the closed loop, so they are bounded statistically.
"""

import collections

import numpy as np
import pytest

from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile import MazeWorld, make_maze, run_maze, segment_point_distance
from seqbook.robots.mobile_batch import BatchMaze

MAZE = make_maze()


def random_floor_poses(n, rng, margin):
    """Poses on the maze floor with the disc at least ``margin`` from every wall."""
    out = []
    while len(out) < n:
        r = MAZE.free[rng.integers(len(MAZE.free), size=4 * n)]
        xy = rng.uniform(r[:, :2], r[:, 2:])
        ok = segment_point_distance(MAZE.walls, xy).min(axis=1) >= margin
        th = rng.uniform(-np.pi, np.pi, ok.sum())
        out.extend(np.column_stack([xy[ok], th]))
    return np.asarray(out[:n])


def test_sensor_readings_identical_at_the_same_poses():
    rng = np.random.default_rng(0)
    poses = random_floor_poses(500, rng, margin=0.0501)
    s_pymunk = MazeWorld(MAZE, poses).sensors()
    s_twin = BatchMaze(MAZE).sensors(poses)
    assert np.abs(s_pymunk - s_twin).max() < 1e-6
    assert (s_twin > 0).mean() > 0.2  # many rays do see a wall


def test_free_motion_is_identical():
    # constant wheel speeds: an arc in open floor, away from the walls for 20 steps
    pose = np.array([[0.0, 0.6, 0.0], [-1.2, 0.6, np.pi / 2]])

    def ctrl(s):
        return np.array([[0.1, 0.12], [0.12, 0.1]])

    a = run_maze(ctrl, 20, pose, MAZE)
    b = BatchMaze(MAZE).run(ctrl, 20, pose)
    assert not a["in_contact"].any()
    assert np.abs(a["poses"] - b["poses"]).max() < 1e-12


@pytest.fixture(scope="module")
def closed_loop():
    B, T = 200, 400
    poses = np.tile(MAZE.home, (B, 1))
    twin = BatchMaze(MAZE).run(random_navigators(B, np.random.default_rng(1), drive=2.5), T, poses)
    ref = run_maze(random_navigators(B, np.random.default_rng(1), drive=2.5), T, poses, MAZE)
    return twin, ref


def test_closed_loop_runs_exercise_turns_goals_and_collisions(closed_loop):
    twin, ref = closed_loop
    goals = MAZE.goals_reached(ref["poses"])
    counts = collections.Counter(g for g in goals if g is not None)
    assert sum(counts.values()) >= 60  # at least 30 % reach a goal after three turns
    assert len(counts) >= 6  # and they spread over the goals
    assert ref["in_contact"].mean() > 0.1  # contacts are common, so the collision code runs
    assert (ref["collisions"] > 0).mean() > 0.5


def test_closed_loop_goal_agreement(closed_loop):
    twin, ref = closed_loop
    g_twin, g_ref = MAZE.goals_reached(twin["poses"]), MAZE.goals_reached(ref["poses"])
    agree = np.mean([a == b for a, b in zip(g_twin, g_ref)])
    assert agree >= 0.95


def test_closed_loop_paths_stay_close(closed_loop):
    twin, ref = closed_loop
    d = np.linalg.norm(twin["poses"][..., :2] - ref["poses"][..., :2], axis=-1)  # (T + 1, B)
    worst = d.max(axis=0)
    # measured (seeds 1-3): 70-75 % of the paths within 1 mm over all 400 steps (most of them
    # equal to rounding), 92-93 % within one robot radius, mean distance 6-12 mm
    assert np.mean(worst < 1e-3) >= 0.6
    assert np.mean(worst < 0.05) >= 0.85
    assert np.mean(d) < 0.03  # mean distance over robots and time (m)
    assert np.mean(twin["collisions"] == ref["collisions"]) >= 0.85


def test_oblique_walls_sensors_and_motion_agree():
    # an octagonal arena: six of its walls are oblique (the general ray-segment path)
    ang = np.deg2rad(22.5 + 45.0 * np.arange(8))
    corners = 0.6 * np.column_stack([np.cos(ang), np.sin(ang)])
    walls = np.stack([corners, np.roll(corners, -1, axis=0)], axis=1)
    rng = np.random.default_rng(5)
    r = rng.uniform(0.3, 0.5, 300)  # the inradius is 0.554, the robot radius 0.05
    a = rng.uniform(-np.pi, np.pi, 300)
    poses = np.column_stack([r * np.cos(a), r * np.sin(a), rng.uniform(-np.pi, np.pi, 300)])
    twin = BatchMaze(walls)
    assert twin._g is not None
    s_ref = MazeWorld(walls, poses).sensors()
    assert np.abs(s_ref - twin.sensors(poses)).max() < 1e-6
    assert (s_ref > 0).mean() > 0.1

    def ctrl(s):  # drive straight: every robot ends up sliding along the walls
        return np.full((s.shape[0], 2), 0.2)

    a = run_maze(ctrl, 60, poses[:50], walls)
    b = twin.run(ctrl, 60, poses[:50])
    assert a["in_contact"][-1].mean() > 0.9
    d = np.linalg.norm(a["poses"][..., :2] - b["poses"][..., :2], axis=-1).max(axis=0)
    # sliding past a vertex touches two walls at once: there the two solvers differ by
    # about 1e-5 m (measured max 1.9e-5 m over 6 s)
    assert d.max() < 1e-4


def test_two_contact_solution_satisfies_the_constraints():
    from seqbook.robots.mobile_batch import _lcp2

    rng = np.random.default_rng(0)
    n1 = rng.normal(size=(2, 1000))
    n2 = rng.normal(size=(2, 1000))
    n1 /= np.linalg.norm(n1, axis=0)
    n2 /= np.linalg.norm(n2, axis=0)
    c = (n1 * n2).sum(0)
    b1, b2 = rng.normal(size=(2, 1000))
    l1, l2 = _lcp2(b1, b2, c)
    # l >= 0, G l >= b, and complementarity l . (G l - b) = 0
    g1, g2 = l1 + c * l2 - b1, c * l1 + l2 - b2
    assert np.all(l1 >= 0) and np.all(l2 >= 0)
    tol = 1e-9 * (1 + np.abs(l1) + np.abs(l2))  # near-opposite normals need large impulses
    assert np.all(g1 >= -tol) and np.all(g2 >= -tol)
    assert np.all(np.abs(l1 * g1) < tol * (1 + l1)) and np.all(np.abs(l2 * g2) < tol * (1 + l2))
