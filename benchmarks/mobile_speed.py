"""Robot-steps per second: the pymunk maze world against its numpy twin.

Run:  python benchmarks/mobile_speed.py [--steps 300]

Rows (same process, same maze, same robot, every step includes the 8 proximity sensors):
  pymunk, 1 robot          one MazeWorld with a single robot
  pymunk, 100 robots       100 robots in one pymunk space (they do not touch or see each other)
  twin, 640 robots         BatchMaze at the GA's batch: 80 individuals x 8 initial states
each once with constant wheel speeds (simulation only) and once closed-loop with random CTRNN
navigators (seqbook.robots.controllers). The ratio is twin / pymunk-1-robot.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from seqbook.robots.controllers import random_navigators
from seqbook.robots.mobile import MazeWorld, make_maze
from seqbook.robots.mobile_batch import BatchMaze


def poses_at_home(maze, B, rng):
    p = np.tile(maze.home, (B, 1))
    p[:, 2] += rng.uniform(-0.5, 0.5, B)  # different headings, so robots spread out
    return p


def time_pymunk(maze, B, steps, closed_loop, repeats=3):
    best = np.inf
    for r in range(repeats):
        poses = poses_at_home(maze, B, np.random.default_rng(r))
        ctrl = random_navigators(B, np.random.default_rng(r), drive=2.5) if closed_loop else None
        world = MazeWorld(maze, poses)
        wheels = np.full((B, 2), 0.15)
        t0 = time.perf_counter()
        for _ in range(steps):
            s = world.sensors()
            world.step(ctrl(s) if closed_loop else wheels)
            _ = world.poses  # read the state, as a recording loop would
        best = min(best, time.perf_counter() - t0)
    return B * steps / best


class _Constant:
    def __init__(self, wheels):
        self.wheels = wheels

    def __call__(self, s):
        return self.wheels


def time_twin(maze, B, steps, closed_loop, repeats=3):
    bm = BatchMaze(maze)
    best = np.inf
    for r in range(repeats):
        poses = poses_at_home(maze, B, np.random.default_rng(r))
        if closed_loop:
            ctrl = random_navigators(B, np.random.default_rng(r), drive=2.5)
        else:
            ctrl = _Constant(np.full((B, 2), 0.15))

        t0 = time.perf_counter()
        bm.run(ctrl, steps, poses, record=False)
        best = min(best, time.perf_counter() - t0)
    return B * steps / best


TARGET = 50.0  # the twin's robot-steps/s over pymunk's with one robot


def main(argv=None) -> list[dict]:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args(argv)
    maze = make_maze()
    print(f"# mobile robot, maze with {len(maze.walls)} walls, {args.steps} steps of 0.1 s")
    print(f"# {platform.processor() or platform.machine()}, numpy {np.__version__}")
    rows = []
    for closed in (False, True):
        name = "CTRNN (closed loop)" if closed else "constant wheels"
        ref = time_pymunk(maze, 1, args.steps, closed)
        for sim, B, rate in [
            ("pymunk", 1, ref),
            ("pymunk, one space", 100, time_pymunk(maze, 100, args.steps // 3, closed)),
            ("numpy twin", 640, time_twin(maze, 640, args.steps, closed)),
        ]:
            rows.append(
                {
                    "controller": name,
                    "simulator": sim,
                    "robots": B,
                    "rate": rate,
                    "ratio": rate / ref,
                }
            )
    print(markdown(rows))
    return rows


def markdown(rows: list[dict]) -> str:
    """The README table of ``rows``."""
    lines = [
        "| controller | simulator | robots | robot-steps/s | vs pymunk, 1 robot | target: twin ≥ 50× |",
        "|---|---|---:|---:|---:|---|",
    ]
    for r in rows:
        mark = (
            ("met" if r["ratio"] >= TARGET else "missed") if r["simulator"] == "numpy twin" else "–"
        )
        lines.append(
            f"| {r['controller']} | {r['simulator']} | {r['robots']} | {r['rate']:,.0f} | "
            f"{r['ratio']:.1f}× | {mark} |"
        )
    return "\n".join(lines)


if __name__ == "__main__":
    main()
