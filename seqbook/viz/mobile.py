"""Top-down drawings of the mobile-robot worlds (maze and objects scene) and animations.

Every ``draw_*`` function takes data and a matplotlib ``ax`` and only draws. The ``animate_*``
functions return the HTML of a ``FuncAnimation`` (``to_jshtml``): show it in a notebook with
``IPython.display.HTML(html)``; it needs no running kernel, so it also plays in the HTML book.
"""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation
from matplotlib.collections import LineCollection
from matplotlib.patches import Circle, Rectangle

from seqbook.viz.animation import offline_jshtml

__all__ = [
    "draw_maze",
    "draw_robot",
    "draw_trajectories",
    "draw_objects_scene",
    "animate_maze",
    "animate_objects",
]

GOAL_COLOURS = plt.get_cmap("tab10")([0, 1, 2, 3, 4, 5, 6, 8])  # no grey: grey = no goal
_OBJECT_RGB = {"red": "#d62728", "blue": "#1f77b4", "green": "#2ca02c"}


def draw_maze(ax, maze, labels: bool = True, goal_alpha: float = 0.25):
    """Walls, home area and the 8 goal areas (labelled by turn string)."""
    ax.add_collection(LineCollection(maze.walls, colors="k", linewidths=1.5))
    h = maze.home_area
    ax.add_patch(Rectangle(h[:2], h[2] - h[0], h[3] - h[1], color="0.8", zorder=0))
    ax.text((h[0] + h[2]) / 2, h[1] + 0.02, "home", ha="center", va="bottom", fontsize=9)
    for k, (name, g) in enumerate(maze.goals.items()):
        ax.add_patch(
            Rectangle(g[:2], g[2] - g[0], g[3] - g[1], color=GOAL_COLOURS[k], alpha=goal_alpha)
        )
        if labels:
            ax.text(*maze.goal_center(name), name, ha="center", va="center", fontsize=9)
    lo, hi = maze.walls.reshape(-1, 2).min(0), maze.walls.reshape(-1, 2).max(0)
    ax.set_xlim(lo[0] - 0.05, hi[0] + 0.05)
    ax.set_ylim(lo[1] - 0.05, hi[1] + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return ax


def draw_robot(ax, pose, robot, sensors=None, color="C1", ray_alpha=0.6):
    """The robot disc with a heading tick and, if ``sensors`` (n_sensors,) is given, its rays.

    A ray is drawn to the sensed wall (reading r gives distance (1 - r) * range from the rim)
    or, when nothing is in range, as a faint full-range line."""
    x, y, th = pose
    R = robot.radius
    artists = [ax.add_patch(Circle((x, y), R, fc=color, ec="k", lw=0.8, zorder=3))]
    artists += ax.plot([x, x + R * np.cos(th)], [y, y + R * np.sin(th)], "k-", lw=1.5, zorder=4)
    if sensors is not None:
        for a, r in zip(robot.sensor_angles, sensors):
            u = np.array([np.cos(th + a), np.sin(th + a)])
            start = np.array([x, y]) + R * u
            length = (1 - r) * robot.sensor_range if r > 0 else robot.sensor_range
            end = start + length * u
            artists += ax.plot(
                *np.stack([start, end]).T,
                color="r" if r > 0 else "0.6",
                lw=0.8,
                alpha=ray_alpha if r > 0 else 0.3,
                zorder=2,
            )
    return artists


def draw_trajectories(ax, poses, goals=None, maze=None, lw=0.8, alpha=0.8):
    """Paths of B robots, shape (T, B, 2 or 3); coloured by the goal reached if ``goals``.

    Parameters
    ----------
    goals : list of str or None, optional
        Goal reached per robot (``maze.goals_reached``); needs ``maze`` for the colours.
    """
    p = np.asarray(poses)
    names = list(maze.goals) if maze is not None else []
    for b in range(p.shape[1]):
        if goals is not None and goals[b] is not None and names:
            c = GOAL_COLOURS[names.index(goals[b])]
        else:
            c = "0.5"
        ax.plot(p[:, b, 0], p[:, b, 1], color=c, lw=lw, alpha=alpha)
        ax.plot(p[0, b, 0], p[0, b, 1], "o", color=c, ms=3)
    return ax


def draw_objects_scene(ax, scene, pose, arm_angle, objects, trajectory=None, camera=True):
    """The arena, the three coloured objects, the robot with its arm (and camera field of view).

    Parameters
    ----------
    scene : ObjectsScene
    pose : (x, y, theta)
    arm_angle : float
        Arm angle relative to the heading (rad).
    objects : ndarray, shape (3, 2)
        Object centres (left, centre, right).
    trajectory : ndarray, shape (T, 2 or 3), optional
    """
    x0, y0, x1, y1 = scene.arena
    artists = [ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, ec="k", lw=1.5))]
    for c, p in zip(scene.colours, objects):
        artists.append(
            ax.add_patch(Circle(p, scene.object_radius, fc=_OBJECT_RGB[c], ec="k", zorder=3))
        )
    if trajectory is not None:
        tr = np.asarray(trajectory)
        artists += ax.plot(tr[:, 0], tr[:, 1], color="0.5", lw=0.8)
    x, y, th = pose
    if camera:
        for a in (th - scene.fov / 2, th + scene.fov / 2):
            artists += ax.plot(
                [x, x + 0.3 * np.cos(a)], [y, y + 0.3 * np.sin(a)], ":", color="0.5", lw=0.8
            )
    artists += draw_robot(ax, pose, scene.robot, color="C1")
    a = th + arm_angle
    artists += ax.plot(
        [x, x + scene.arm_length * np.cos(a)],
        [y, y + scene.arm_length * np.sin(a)],
        color="k",
        lw=3,
        solid_capstyle="round",
        zorder=5,
    )
    ax.set_xlim(x0 - 0.05, x1 + 0.05)
    ax.set_ylim(y0 - 0.05, y1 + 0.05)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    return artists


def _frames(n: int, max_frames: int) -> np.ndarray:
    return np.unique(np.linspace(0, n - 1, min(n, max_frames)).round().astype(int))


def animate_maze(maze, poses, robot, sensors=None, max_frames: int = 60, interval: int = 80,
                 figsize=(7, 4), dpi=72, title="robots in the maze",
                 progress: bool = True) -> str:  # fmt: skip
    """HTML animation (JavaScript player) of robots moving through the maze.

    Parameters
    ----------
    poses : ndarray, shape (T, B, 3)
    sensors : ndarray, shape (T - 1, B, n_sensors), optional
        Drawn as rays for every robot.
    max_frames : int
        Frames are sub-sampled evenly to at most this many.
    progress : bool
        A tqdm bar on stderr counts the rendered frames (a few seconds for tens of frames).
    """
    p = np.asarray(poses)
    frames = _frames(p.shape[0], max_frames)
    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    draw_maze(ax, maze)
    ax.set_title(title)
    trails = [ax.plot([], [], lw=0.8, color=f"C{b % 10}")[0] for b in range(p.shape[1])]
    dynamic: list = []

    def update(k):
        t = frames[k]
        for a in dynamic:
            a.remove()
        dynamic.clear()
        for b, line in enumerate(trails):
            line.set_data(p[: t + 1, b, 0], p[: t + 1, b, 1])
            s = None if sensors is None else sensors[min(t, len(sensors) - 1), b]
            dynamic.extend(draw_robot(ax, p[t, b], robot, s, color=f"C{b % 10}"))
        return trails + dynamic

    anim = FuncAnimation(fig, update, frames=len(frames), interval=interval, blit=False)
    html = offline_jshtml(anim, progress=progress, desc=title)
    plt.close(fig)
    return html


def animate_objects(scene, result, max_frames: int = 60, interval: int = 80, figsize=(5, 4.5),
                    dpi=72, title="objects scene", progress: bool = True) -> str:  # fmt: skip
    """HTML animation of an objects-scene episode (``run_objects`` output); ``progress``: a tqdm
    bar on stderr counts the rendered frames."""
    n = len(result["poses"])
    frames = _frames(n, max_frames)
    fig, ax = plt.subplots(figsize=figsize, dpi=dpi)
    ax.set_title(title)

    def update(k):
        t = frames[k]
        ax.clear()
        ax.set_title(f"{title}  (t = {t * scene.robot.dt:.2f} s)")
        return draw_objects_scene(
            ax,
            scene,
            result["poses"][t],
            result["arm_angle"][t],
            result["objects"][t],
            trajectory=result["poses"][: t + 1],
        )

    anim = FuncAnimation(fig, update, frames=len(frames), interval=interval, blit=False)
    html = offline_jshtml(anim, progress=progress, desc=title)
    plt.close(fig)
    return html
