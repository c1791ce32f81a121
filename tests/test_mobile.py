"""The pymunk mobile-robot world: maze geometry, sensors, collisions, goals, bad input."""

import numpy as np
import pytest

from seqbook.robots.controllers import CTRNNController, random_navigators
from seqbook.robots.mobile import (
    TURN_STRINGS,
    MazeWorld,
    RobotSpec,
    make_maze,
    run_maze,
    walls_from_rectangles,
)
from seqbook.robots.mobile_batch import BatchMaze

MAZE = make_maze()
SPEC = RobotSpec()


def constant(wheels):
    w = np.asarray(wheels, dtype=float)
    return lambda s: np.broadcast_to(w, (s.shape[0], 2))


def test_walls_of_union_merge_shared_edges():
    # two unit squares side by side make one 2 x 1 rectangle: 4 walls, total length 6
    w = walls_from_rectangles([[0, 0, 1, 1], [1, 0, 2, 1]])
    assert len(w) == 4
    assert np.isclose(np.linalg.norm(w[:, 1] - w[:, 0], axis=1).sum(), 6.0)
    # an L shape: 6 walls, perimeter 8
    w = walls_from_rectangles([[0, 0, 2, 1], [0, 1, 1, 2]])
    assert len(w) == 6
    assert np.isclose(np.linalg.norm(w[:, 1] - w[:, 0], axis=1).sum(), 8.0)


def test_maze_goals_follow_the_turn_strings():
    assert MAZE.goal_names == TURN_STRINGS
    j1 = MAZE.junctions[0]
    for name in TURN_STRINGS:
        c = MAZE.goal_center(name)
        # first turn: left = west, right = east of the first junction
        assert (c[0] < j1[0]) == (name[0] == "L")
        # second turn: heading west, right is north; heading east, left is north
        north = (name[0] == "L") == (name[1] == "R")
        assert (c[1] > j1[1]) == north
    # goals are disjoint, on the floor, and far from home
    centres = np.stack([MAZE.goal_center(n) for n in TURN_STRINGS])
    d = np.linalg.norm(centres[:, None] - centres[None], axis=-1)
    assert d[~np.eye(8, dtype=bool)].min() > 0.3
    assert MAZE.contains(centres).all()
    assert np.linalg.norm(centres - MAZE.home[:2], axis=1).min() > 0.5


def test_goal_reached_is_the_first_goal_entered():
    a, b = MAZE.goal_center("LRL"), MAZE.goal_center("RRR")
    path = np.stack([np.zeros(2), a, b])
    assert MAZE.goal_reached(path) == "LRL"
    assert MAZE.goal_reached(path[[0, 2, 1]]) == "RRR"
    assert MAZE.goal_reached(np.zeros((5, 2))) is None
    both = np.stack([path, np.zeros((3, 2))], axis=1)
    assert MAZE.goals_reached(both) == ["LRL", None]


def test_sensors_at_home_read_the_side_walls():
    w = MazeWorld(MAZE, MAZE.home[None])
    s = w.sensors()[0]
    # corridor half-width 0.15, radius 0.05, range 0.15: side walls at 0.1 from the rim
    side = 1.0 - (0.15 - SPEC.radius) / SPEC.sensor_range
    assert np.allclose(s[[0, 5]], side, atol=1e-12)
    assert np.allclose(s[[1, 2, 3, 4]], 0.0)  # the trunk is open ahead
    # the rear sensors at +-170 deg: the dead end is 0.2 m behind the centre, beyond range
    assert np.allclose(s[[6, 7]], 0.0)
    assert np.all((s >= 0) & (s <= 1))


def test_driving_into_the_end_wall_stops_and_counts_one_collision():
    out = run_maze(constant([0.2, 0.2]), 80, MAZE.home[None], MAZE)
    y_stop = MAZE.junctions[0][1] + 0.15 - SPEC.radius  # top wall of the first bar minus R
    y = out["poses"][:, 0, 1]
    assert abs(y[-1] - y_stop) < 2 * SPEC.collision_slop
    assert y.max() < y_stop + SPEC.max_speed * SPEC.dt  # never passes the wall by a step
    assert out["collisions"][0] == 1
    assert out["in_contact"][-10:, 0].all()


def test_robot_slides_along_a_wall():
    # in the level-1 bar, heading 30 deg north of east, it meets the top wall and slides east
    pose = np.array([[0.4, 0.6037, np.deg2rad(30.0)]])
    out = run_maze(constant([0.2, 0.2]), 30, pose, MAZE)
    p = out["poses"][:, 0]
    top = MAZE.junctions[0][1] + 0.15 - SPEC.radius
    # the contact solver leaves at most the slop (1 mm) of overlap, plus what it corrects
    assert np.all(p[-10:, 1] > top - 1e-9)
    assert np.all(p[-10:, 1] < top + 2 * SPEC.collision_slop)
    # along the wall the robot keeps the tangential velocity v cos(30 deg)
    vx = np.diff(p[-10:, 0]) / SPEC.dt
    assert np.allclose(vx, 0.2 * np.cos(np.deg2rad(30.0)), rtol=1e-6)
    assert out["collisions"][0] == 1


def test_differential_drive_turns_on_the_spot():
    out = run_maze(constant([-0.045, 0.045]), 10, MAZE.home[None], MAZE)
    # omega = (v_r - v_l) / b = 1 rad/s, no translation; first step keeps the zero velocity
    assert np.allclose(out["poses"][-1, 0, :2], MAZE.home[:2], atol=1e-12)
    assert np.isclose(out["poses"][-1, 0, 2] - MAZE.home[2], 9 * SPEC.dt * 1.0)


def test_same_seed_same_trajectory_fresh_space_each_episode():
    poses = np.tile(MAZE.home, (6, 1))

    def episode(seed):
        c = random_navigators(6, np.random.default_rng(3), drive=2.5)
        return run_maze(c, 120, poses, MAZE, sensor_noise=0.02, rng=np.random.default_rng(seed))

    a, b, c = episode(0), episode(0), episode(1)
    assert np.array_equal(a["poses"], b["poses"])
    assert np.array_equal(a["sensors"], b["sensors"])
    assert np.array_equal(a["collisions"], b["collisions"])
    assert np.abs(a["poses"] - c["poses"]).max() > 1e-3  # the noise seed matters


def test_nan_wheels_raise():
    w = MazeWorld(MAZE, MAZE.home[None])
    with pytest.raises(ValueError, match="finite"):
        w.step(np.array([[np.nan, 0.1]]))
    with pytest.raises(ValueError, match="max_speed"):
        w.step(np.array([[0.5, 0.1]]))
    with pytest.raises(ValueError, match="shape"):
        w.step(np.array([0.1, 0.1]))
    bm = BatchMaze(MAZE)
    with pytest.raises(ValueError, match="finite"):
        bm.run(constant([np.nan, 0.0]), 3, MAZE.home[None])


def test_robot_inside_a_wall_raises():
    on_wall = np.array([[0.0, -0.35 - 0.16 + 0.2, 0.0]])  # centre 0.04 m from the home dead end
    with pytest.raises(ValueError, match="overlaps a wall"):
        MazeWorld(MAZE, on_wall)
    in_block = np.array([[0.5, 0.0, 0.0]])  # inside the solid block right of the trunk
    with pytest.raises(ValueError, match="maze floor"):
        MazeWorld(MAZE, in_block)
    with pytest.raises(ValueError, match="overlaps a wall"):
        BatchMaze(MAZE).run(constant([0, 0]), 1, on_wall)


def test_unknown_goal_name_raises():
    with pytest.raises(ValueError, match="unknown goal name 'LLX'"):
        MAZE.goal("LLX")
    with pytest.raises(ValueError, match="unknown goal name"):
        MAZE.goal_center("left")


def test_bad_maze_and_robot_parameters_raise():
    with pytest.raises(ValueError, match="a3 \\+ width < a1"):
        make_maze(arms=(0.5, 0.6, 0.45))
    with pytest.raises(ValueError, match="radius"):
        RobotSpec(radius=-1.0)
    with pytest.raises(ValueError, match="poses"):
        MazeWorld(MAZE, np.zeros((2, 2)))


def test_ctrnn_controller_shapes_and_limits():
    c = random_navigators(7, np.random.default_rng(0))
    s = np.random.default_rng(1).uniform(0, 1, (7, 8))
    w = c(s)
    assert w.shape == (7, 2)
    assert np.all(np.abs(w) < SPEC.max_speed)
    u1 = c.u.copy()
    c.reset()
    assert np.array_equal(c.u, np.zeros((7, 5)))
    assert not np.array_equal(u1, c.u)
    with pytest.raises(ValueError, match="tau must be >= 1"):
        CTRNNController(c.W, c.W_in, c.b, 0.5 * np.ones((7, 5)), c.W_out, c.b_out, 0.2)


def test_funnel_narrows_every_junction_approach_and_keeps_the_floor():
    m = make_maze(arms=(1.2, 0.9, 0.45), neck=0.13)
    plain = make_maze(arms=(1.2, 0.9, 0.45))
    assert np.array_equal(m.free, plain.free) and len(m.walls) == len(plain.walls) + 7 * 6
    bm = BatchMaze(m)
    # in the trunk's neck (0.15-0.30 m before junction 0 at y = 0.6) a robot on the axis reads
    # both neck walls at 1.5 cm from its rim; in the plain trunk the walls are 10 cm away
    pose = np.array([[0.0, 0.38, np.pi / 2]])
    s_f, s_p = bm.sensors(pose)[0], BatchMaze(plain).sensors(pose)[0]
    assert s_f[0] > s_p[0] + 0.3 and s_f[5] > s_p[5] + 0.3
    # a robot 4 cm off the axis fits the plain corridor but not the neck
    with pytest.raises(ValueError):
        MazeWorld(m, np.array([[0.04, 0.38, np.pi / 2]]))
    MazeWorld(plain, np.array([[0.04, 0.38, np.pi / 2]]))
    # driving straight up the axis from home passes the neck and stops at the end wall
    out = run_maze(constant([0.2, 0.2]), 60, m.home[None], walls=m)
    assert out["poses"][-1, 0, 1] == pytest.approx(0.6 + 0.15 - 0.05, abs=2e-3)
    assert abs(out["poses"][:, 0, 0]).max() < 1e-9


def test_funnel_that_does_not_fit_raises():
    with pytest.raises(ValueError, match="does not fit"):
        make_maze(neck=0.13, neck_length=0.2)  # the level-2 straight is 0.3 m
    with pytest.raises(ValueError, match="narrower"):
        make_maze(neck=0.3)
    with pytest.raises(ValueError, match="positive"):
        make_maze(neck=0.13, taper_length=0.0)
