"""Putting maze robots at new poses: the pymunk world and the numpy twin's step-wise robots."""

from __future__ import annotations

import numpy as np
import pytest

from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile import MazeWorld, make_maze
from seqbook.robots.mobile_batch import BatchMaze

MAZE = make_maze()
B = 3
HOME = np.tile(MAZE.home, (B, 1))
WHEELS = np.array([[0.1, 0.12], [0.15, 0.15], [0.05, 0.0]])


def test_stepping_the_twin_robots_equals_run():
    bm = BatchMaze(MAZE)
    ref = bm.run(random_navigators(B, np.random.default_rng(4)), 80, HOME)
    ctrl = random_navigators(B, np.random.default_rng(4))
    robots = bm.robots(HOME)
    poses, coll = [robots.poses], []
    for _ in range(80):
        ev = robots.step(ctrl(robots.sensors()))
        poses.append(robots.poses)
        coll.append(ev["collision"])
    assert np.array_equal(np.array(poses), ref["poses"])
    assert np.array_equal(np.sum(coll, axis=0), ref["collisions"])


@pytest.mark.parametrize("kind", ["pymunk", "twin"])
def test_a_moved_robot_drives_on_from_its_new_pose(kind):
    world = MazeWorld(MAZE, HOME) if kind == "pymunk" else BatchMaze(MAZE).robots(HOME)
    fresh_poses = HOME.copy()
    fresh_poses[1] = MAZE.home + [0.0, 0.3, 0.2]
    fresh = (
        MazeWorld(MAZE, fresh_poses) if kind == "pymunk" else BatchMaze(MAZE).robots(fresh_poses)
    )
    for _ in range(5):
        world.step(WHEELS)
    moved_before = world.poses.copy()
    world.set_poses(fresh_poses[1], rows=[1])
    np.testing.assert_allclose(world.poses[1], fresh_poses[1], atol=1e-12)
    np.testing.assert_array_equal(world.poses[[0, 2]], moved_before[[0, 2]])
    # from rest at the new pose it moves like a robot started there
    for _ in range(10):
        world.step(WHEELS)
        fresh.step(WHEELS)
    np.testing.assert_allclose(world.poses[1], fresh.poses[1], atol=1e-9)
    # and its sensors see what a robot there sees
    np.testing.assert_allclose(world.sensors()[1], fresh.sensors()[1], atol=1e-9)


@pytest.mark.parametrize("kind", ["pymunk", "twin"])
def test_bad_poses_are_refused_and_nothing_moves(kind):
    world = MazeWorld(MAZE, HOME) if kind == "pymunk" else BatchMaze(MAZE).robots(HOME)
    before = world.poses.copy()
    with pytest.raises(ValueError, match="overlaps a wall|inside a wall block"):
        world.set_poses([[0.0, 0.0, 0.0], [5.0, 5.0, 0.0]], rows=[0, 1])
    with pytest.raises(ValueError, match=r"poses must have shape \(3,\) or \(2, 3\)"):
        world.set_poses(np.zeros((3, 3)), rows=[0, 1])
    with pytest.raises(ValueError, match="robot indices"):
        world.set_poses(MAZE.home, rows=[3])
    with pytest.raises(ValueError, match="repeat"):
        world.set_poses(MAZE.home, rows=[1, 1])
    with pytest.raises(ValueError, match="finite"):
        world.set_poses([np.nan, 0.0, 0.0], rows=[0])
    np.testing.assert_array_equal(world.poses, before)
    world.set_poses(HOME + [0.0, 0.05, 0.0], rows=np.array([True, True, True]))
    np.testing.assert_allclose(world.poses[:, 1], 0.05)


def test_worlds_introduce_themselves():
    w = MazeWorld(MAZE, HOME)
    assert repr(w) == f"MazeWorld(B=3, walls={len(MAZE.walls)}, collisions=[0, 0, 0])"
    bm = BatchMaze(MAZE)
    assert repr(bm) == f"BatchMaze(walls={len(MAZE.walls)}, n_iterations=10)"
    assert repr(bm.robots(HOME)) == f"MazeRobots(B=3, walls={len(MAZE.walls)})"
