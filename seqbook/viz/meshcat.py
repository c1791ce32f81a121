"""meshcat scenes and animations of the robots, shown as static HTML without a server.

meshcat's ``Visualizer`` sends every command to a *window*; normally that window talks to a
ZeroMQ server running in a subprocess, which keeps the scene tree and, asked for
``get_scene``, returns a self-contained HTML page (the viewer's JavaScript inlined, the
commands embedded as base64 msgpack). Here the window is a ``RecordingWindow``: it keeps the
scene tree itself and builds the page with meshcat's own server code, called in-process on a
bridge object that never binds a socket. So the page is the one ``static_html()`` would give,
but no server, socket or subprocess is started.

Typical use in a notebook::

    from seqbook.viz import meshcat as mv
    vis = mv.animate_humanoid(q_teach, obj_pos=obj_teach, compare=q_gen, compare_obj_pos=obj_gen)
    mv.embed(vis)                # an <iframe srcdoc=...>; several per notebook do not collide
    mv.save_html(vis, "scene.html")

Links are drawn as cylinders between the endpoints of each robot's ``segments(q)``
(``seqbook.robots.puma560`` and ``seqbook.robots.humanoid``). Each page carries the meshcat
bundle (~0.85 MB) once.
"""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import numpy as np
import umsgpack
from IPython.display import HTML

with warnings.catch_warnings():  # meshcat's server module imports a deprecated pyzmq module
    warnings.simplefilter("ignore", DeprecationWarning)
    from meshcat import Visualizer
    from meshcat import geometry as g
    from meshcat.animation import Animation, AnimationClip, AnimationTrack
    from meshcat.servers.tree import SceneTree
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

from seqbook.robots import humanoid as hum
from seqbook.robots import puma560 as puma

__all__ = [
    "COLORS",
    "LiveViewer",
    "RecordingWindow",
    "add_links",
    "animate_humanoid",
    "animate_links",
    "animate_puma",
    "embed",
    "humanoid_scene",
    "new_visualizer",
    "puma_scene",
    "save_html",
    "set_camera",
    "static_html",
]

COLORS = {
    "teach": 0x3C6FB4,  # teaching / reference robot
    "gen": 0xE8811A,  # generated / network robot
    "puma": 0xB4B4B4,
    "table": 0x9C7A54,
    "box": 0xC83232,
    "ball": 0x2E9E4F,
}


# ---------------------------------------------------------------------------------------------
# the window that records instead of sending
# ---------------------------------------------------------------------------------------------
class _Reply:
    """Stands in for the bridge's ZeroMQ socket: keeps the last reply."""

    def __init__(self):
        self.last = b""

    def send(self, data: bytes) -> None:
        self.last = data


def _bridge():
    """meshcat's server-side scene logic without its sockets (``__init__`` is not run)."""
    bridge = object.__new__(ZMQWebSocketBridge)
    bridge.tree = SceneTree()
    bridge.websocket_pool = set()
    bridge.zmq_socket = _Reply()
    return bridge


class RecordingWindow:
    """A meshcat window that records commands and renders the static page in-process.

    ``send`` packs each command exactly as meshcat's ``ViewerWindow`` does (type, path,
    msgpack) and hands the frames to meshcat's own server handler, which updates the scene
    tree; ``get_scene`` asks the same handler for the page.

    Attributes
    ----------
    n_commands : int
        Commands recorded so far.
    """

    def __init__(self):
        self._bridge = _bridge()
        self.n_commands = 0
        self.web_url = None

    def send(self, command) -> None:
        data = command.lower()
        frames = [
            data["type"].encode("utf-8"),
            data.get("path", "").encode("utf-8"),
            umsgpack.packb(data),
        ]
        self._bridge.handle_zmq(frames)
        reply = self._bridge.zmq_socket.last
        if reply != b"ok":
            raise RuntimeError(f"meshcat rejected a {data['type']!r} command: {reply!r}")
        self.n_commands += 1

    def get_scene(self) -> str:
        self._bridge.handle_zmq([b"get_scene"])
        return self._bridge.zmq_socket.last.decode("utf-8")

    def open(self):
        raise RuntimeError(
            "a recording visualizer has no server to open; use embed() or save_html()"
        )

    def close(self) -> None:
        pass


def new_visualizer() -> Visualizer:
    """A meshcat ``Visualizer`` on a ``RecordingWindow`` (no server, nothing to close)."""
    return Visualizer(window=RecordingWindow())


def static_html(vis: Visualizer) -> str:
    """The self-contained HTML page of the scene (meshcat's ``static_html``)."""
    return vis.static_html()


def embed(vis: Visualizer, height: int = 420) -> HTML:
    """Show the scene in a notebook: an ``<iframe srcdoc=...>`` holding the static page.

    Parameters
    ----------
    vis : meshcat.Visualizer
        A visualizer from ``new_visualizer`` (or any whose window can ``get_scene``).
    height : int
        Height of the frame in pixels.
    """
    if isinstance(height, bool) or not isinstance(height, (int, np.integer)) or height < 50:
        raise ValueError(f"height must be an integer number of pixels >= 50, got {height!r}")
    return vis.render_static(height=int(height))


def save_html(vis: Visualizer, path) -> Path:
    """Write the static page to ``path`` (a self-contained .html file); returns the path."""
    path = Path(os.fspath(path))
    path.write_text(static_html(vis), encoding="utf-8")
    return path


# ---------------------------------------------------------------------------------------------
# geometry helpers
# ---------------------------------------------------------------------------------------------
def _check_segments(seg, name: str = "segments") -> np.ndarray:
    seg = np.asarray(seg, dtype=float)
    if seg.ndim < 3 or seg.shape[-2:] != (2, 3):
        raise ValueError(f"{name} must have shape (..., S, 2, 3), got {seg.shape}")
    if not np.isfinite(seg).all():
        raise ValueError(f"{name} contains NaN or inf")
    return seg


def _link_frames(seg: np.ndarray):
    """Poses of y-axis cylinders spanning segments (..., 2, 3).

    Returns the centre (..., 3), the rotation (..., 3, 3) taking +y to the segment direction,
    and the length (...,).
    """
    a, b = seg[..., 0, :], seg[..., 1, :]
    d = b - a
    length = np.linalg.norm(d, axis=-1)
    y = d / np.maximum(length, 1e-12)[..., None]
    y = np.where((length > 1e-12)[..., None], y, np.array([0.0, 1.0, 0.0]))
    # any unit vector not parallel to y, then Gram-Schmidt
    ref = np.where(
        (np.abs(y[..., 2]) < 0.9)[..., None], np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0])
    )
    x = np.cross(y, ref)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    z = np.cross(x, y)
    R = np.stack([x, y, z], axis=-1)  # columns: the cylinder's x, y, z axes
    return 0.5 * (a + b), R, length


def _quaternion_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternions (x, y, z, w) of rotation matrices (..., 3, 3), three.js order."""
    m = R
    w = np.sqrt(np.maximum(0.0, 1.0 + m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2])) / 2
    x = np.sqrt(np.maximum(0.0, 1.0 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2])) / 2
    y = np.sqrt(np.maximum(0.0, 1.0 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2])) / 2
    z = np.sqrt(np.maximum(0.0, 1.0 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2])) / 2
    x = np.copysign(x, m[..., 2, 1] - m[..., 1, 2])
    y = np.copysign(y, m[..., 0, 2] - m[..., 2, 0])
    z = np.copysign(z, m[..., 1, 0] - m[..., 0, 1])
    q = np.stack([x, y, z, w], axis=-1)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def _pose(centre, R=None) -> np.ndarray:
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = R
    T[:3, 3] = centre
    return T


def _material(color: int, opacity: float = 1.0) -> g.MeshLambertMaterial:
    if not 0.0 < opacity <= 1.0:
        raise ValueError(f"opacity must be in (0, 1], got {opacity}")
    return g.MeshLambertMaterial(color=int(color), opacity=float(opacity))


def set_camera(vis: Visualizer, target=(0.0, 0.0, 0.0), offset=(1.0, 0.6, 0.6)) -> None:
    """Point meshcat's default camera at ``target`` from ``target + offset`` (world frame, m)."""
    target = np.asarray(target, dtype=float)
    dx, dy, dz = np.asarray(offset, dtype=float)
    vis["/Cameras/default"].set_transform(_pose(target))
    # the camera object lives in a y-up frame: world (x, y, z) -> (x, z, -y)
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(dx), float(dz), float(-dy)]
    )


def add_links(vis: Visualizer, seg, radii, color: int = COLORS["teach"], opacity: float = 1.0):
    """Add one cylinder per segment under ``vis`` (children ``link00``, ``link01``, ...).

    Parameters
    ----------
    vis : meshcat.Visualizer
        The node under which the links go (e.g. ``vis["teach/robot"]``).
    seg : array_like, shape (S, 2, 3)
        Segment endpoints [m] (a robot's ``segments(q)``).
    radii : array_like, shape (S,)
        Cylinder radii [m].
    color : int
        0xRRGGBB.
    opacity : float
        In (0, 1]; below 1 the links are transparent.
    """
    seg = _check_segments(seg)
    radii = np.asarray(radii, dtype=float)
    if seg.ndim != 3 or radii.shape != seg.shape[:1]:
        raise ValueError(
            f"seg must have shape (S, 2, 3) and radii (S,), got {seg.shape} and {radii.shape}"
        )
    centre, R, length = _link_frames(seg)
    mat = _material(color, opacity)
    for i in range(seg.shape[0]):
        node = vis[f"link{i:02d}"]
        node.set_object(g.Cylinder(float(max(length[i], 1e-4)), float(radii[i])), mat)
        node.set_transform(_pose(centre[i], R[i]))
    return vis


def animate_links(anim: Animation, vis: Visualizer, segs, fps: float = 10.0) -> None:
    """Add the tracks of moving links (made by ``add_links`` from ``segs[0]``) to ``anim``.

    Parameters
    ----------
    anim : meshcat.animation.Animation
    vis : meshcat.Visualizer
        The node given to ``add_links``.
    segs : array_like, shape (T, S, 2, 3)
        Segment endpoints over time; each link keeps its length (rigid links).
    fps : float
        Frames per second of playback.
    """
    segs = _check_segments(segs)
    if segs.ndim != 4:
        raise ValueError(f"segs must have shape (T, S, 2, 3), got {segs.shape}")
    centre, R, length = _link_frames(segs)
    if np.abs(length - length[:1]).max() > 1e-6:
        raise ValueError("segs: link lengths change over time; links must be rigid")
    quat = _quaternion_xyzw(R)
    frames = list(range(segs.shape[0]))
    for i in range(segs.shape[1]):
        path = vis[f"link{i:02d}"].path
        anim.clips[path] = AnimationClip(
            tracks={
                "position": AnimationTrack("position", "vector3", frames, centre[:, i].tolist()),
                "quaternion": AnimationTrack(
                    "quaternion", "quaternion", frames, quat[:, i].tolist()
                ),
            },
            fps=float(fps),
        )


def _animate_points(anim: Animation, node: Visualizer, pos: np.ndarray, fps: float) -> None:
    frames = list(range(pos.shape[0]))
    anim.clips[node.path] = AnimationClip(
        tracks={"position": AnimationTrack("position", "vector3", frames, pos.tolist())},
        fps=float(fps),
    )


# ---------------------------------------------------------------------------------------------
# the humanoid's world
# ---------------------------------------------------------------------------------------------
def _table(vis: Visualizer, p: hum.WorldParams) -> None:
    (x0, x1), (y0, y1) = p.table_x, p.table_y
    top = vis["table/top"]
    top.set_object(g.Box([x1 - x0, y1 - y0, p.table_thickness]), _material(COLORS["table"]))
    top.set_transform(_pose([(x0 + x1) / 2, (y0 + y1) / 2, p.table_z - p.table_thickness / 2]))
    leg_h = p.table_z - p.table_thickness
    for j, (x, y) in enumerate([(x0, y0), (x0, y1), (x1, y0), (x1, y1)]):
        leg = vis[f"table/leg{j}"]
        leg.set_object(g.Box([0.02, 0.02, leg_h]), _material(COLORS["table"]))
        leg.set_transform(
            _pose([x + 0.01 * np.sign((x0 + x1) / 2 - x), y + 0.01 * np.sign(-y), leg_h / 2])
        )


def _object(vis: Visualizer, obj: str, pos, p: hum.WorldParams, opacity: float = 1.0) -> None:
    if obj == "box":
        vis.set_object(g.Box(list(p.box_size)), _material(COLORS["box"], opacity))
    elif obj == "ball":
        vis.set_object(g.Sphere(p.ball_radius), _material(COLORS["ball"], opacity))
    else:
        raise ValueError(f"obj must be 'box' or 'ball', got {obj!r}")
    vis.set_transform(_pose(pos))


def _check_q(q, n: int, name: str) -> np.ndarray:
    q = np.asarray(q, dtype=float)
    if q.ndim == 0 or q.shape[-1] != n or not np.isfinite(q).all():
        raise ValueError(f"{name} must be a finite array of shape (..., {n}), got shape {q.shape}")
    return q


def humanoid_scene(
    q=None,
    obj_pos=None,
    obj: str = "box",
    vis: Visualizer | None = None,
    params: hum.WorldParams | None = None,
    color: int = COLORS["teach"],
) -> Visualizer:
    """A still scene: the humanoid at ``q``, its table and the object.

    Parameters
    ----------
    q : array_like, shape (10,), optional
        Head and arm joints [rad] (default: home, looking at the object).
    obj_pos : array_like, shape (3,), optional
        Object centre [m] (default: resting at ``DEFAULT_OBJECT_XY``); ``None`` with
        ``obj=None`` draws no object.
    obj : {"box", "ball", None}
    vis : meshcat.Visualizer, optional
        Where to draw (default: a new recording visualizer).
    params : WorldParams, optional
    color : int

    Returns
    -------
    meshcat.Visualizer
    """
    vis = new_visualizer() if vis is None else vis
    p = hum.WorldParams() if params is None else params
    if obj_pos is None and obj is not None:
        xy = hum.DEFAULT_OBJECT_XY
        half = p.box_size[2] / 2 if obj == "box" else p.ball_radius
        obj_pos = np.array([xy[0], xy[1], p.table_z + half])
    if q is None:
        head = hum.look_at(obj_pos if obj_pos is not None else [0.16, 0.0, p.table_z])
        q = np.concatenate([head, hum.HOME])
    q = _check_q(q, 10, "q")
    _table(vis["humanoid"], p)
    if obj is not None:
        _object(vis["humanoid/object"], obj, _check_q(obj_pos, 3, "obj_pos"), p)
    add_links(vis["humanoid/robot"], hum.segments(q), hum.SEGMENT_RADII, color)
    set_camera(vis, target=(0.12, 0.0, 0.25), offset=(0.75, 0.55, 0.35))
    return vis


def puma_scene(q=None, vis: Visualizer | None = None, color: int = COLORS["puma"]) -> Visualizer:
    """A still scene of the PUMA 560 at ``q`` (shape (6,), default ``qz``)."""
    vis = new_visualizer() if vis is None else vis
    q = puma.qz if q is None else q
    q = _check_q(q, 6, "q")
    add_links(vis["puma/robot"], puma.segments(q), puma.SEGMENT_RADII, color)
    set_camera(vis, target=(0.3, 0.0, 0.7), offset=(1.8, 1.2, 0.8))
    return vis


def _layout(layout: str, spacing: float) -> np.ndarray:
    if layout == "overlay":
        return np.zeros(3)
    if layout == "side":
        return np.array([0.0, -spacing, 0.0])
    raise ValueError(f"layout must be 'overlay' or 'side', got {layout!r}")


def animate_humanoid(
    q,
    obj_pos=None,
    obj: str = "box",
    compare=None,
    compare_obj_pos=None,
    layout: str = "overlay",
    fps: float = 10.0,
    vis: Visualizer | None = None,
    params: hum.WorldParams | None = None,
    repetitions: int = 1000,
) -> Visualizer:
    """Animate a humanoid trajectory, optionally against a second one (teaching vs generated).

    Parameters
    ----------
    q : array_like, shape (T, 10)
        Head and arm joints [rad] over time (e.g. ``unscale_joints(demos.sense[b])``).
    obj_pos : array_like, shape (T, 3), optional
        Object centre over time (``None``: no object).
    obj : {"box", "ball"}
    compare : array_like, shape (T2, 10), optional
        A second trajectory, drawn in the second colour.
    compare_obj_pos : array_like, shape (T2, 3), optional
    layout : {"overlay", "side"}
        Overlay: the second robot transparent in the same place; side: a second table 0.7 m
        to the robot's right.
    fps : float
        Playback frames per second (the world's step is 0.1 s: 10 is real time).
    vis : meshcat.Visualizer, optional
    params : WorldParams, optional
    repetitions : int
        How often the animation loops.

    Returns
    -------
    meshcat.Visualizer
    """
    vis = new_visualizer() if vis is None else vis
    p = hum.WorldParams() if params is None else params
    runs = [("teach", q, obj_pos, COLORS["teach"], 1.0, np.zeros(3))]
    if compare is not None:
        off = _layout(layout, 0.7)
        opacity = 0.55 if layout == "overlay" else 1.0
        runs.append(("gen", compare, compare_obj_pos, COLORS["gen"], opacity, off))
    anim = Animation(default_framerate=fps)
    for name, qs, ops, color, opacity, off in runs:
        qs = _check_q(qs, 10, f"{name} joints")
        if qs.ndim != 2:
            raise ValueError(f"{name} joints must have shape (T, 10), got {qs.shape}")
        root = vis[f"humanoid/{name}"]
        root.set_transform(_pose(off))
        if name == "teach" or layout == "side":
            _table(root, p)
        segs = hum.segments(qs)
        add_links(root["robot"], segs[0], hum.SEGMENT_RADII, color, opacity)
        animate_links(anim, root["robot"], segs, fps)
        if ops is not None:
            ops = _check_q(ops, 3, f"{name} object positions")
            if ops.shape != (qs.shape[0], 3):
                raise ValueError(
                    f"{name} object positions must have shape ({qs.shape[0]}, 3), got {ops.shape}"
                )
            _object(root["object"], obj, ops[0], p, opacity)
            _animate_points(anim, root["object"], ops, fps)
    vis.set_animation(anim, play=True, repetitions=int(repetitions))
    target = (0.12, -0.35 if (compare is not None and layout == "side") else 0.0, 0.25)
    far = 1.6 if (compare is not None and layout == "side") else 1.0
    set_camera(vis, target=target, offset=(0.75 * far, 0.55 * far, 0.35 * far))
    return vis


def animate_puma(
    q,
    compare=None,
    layout: str = "overlay",
    fps: float = 25.0,
    vis: Visualizer | None = None,
    repetitions: int = 1000,
) -> Visualizer:
    """Animate PUMA 560 joint trajectories ``q`` (T, 6), optionally against ``compare``
    (T2, 6) in a second colour (overlaid transparently, or ``layout="side"``: 1.5 m apart)."""
    vis = new_visualizer() if vis is None else vis
    runs = [("teach", q, COLORS["puma"], 1.0, np.zeros(3))]
    if compare is not None:
        off = _layout(layout, 1.5)
        runs.append(("gen", compare, COLORS["gen"], 0.55 if layout == "overlay" else 1.0, off))
    anim = Animation(default_framerate=fps)
    for name, qs, color, opacity, off in runs:
        qs = _check_q(qs, 6, f"{name} joints")
        if qs.ndim != 2:
            raise ValueError(f"{name} joints must have shape (T, 6), got {qs.shape}")
        root = vis[f"puma/{name}"]
        root.set_transform(_pose(off))
        segs = puma.segments(qs)
        add_links(root["robot"], segs[0], puma.SEGMENT_RADII, color, opacity)
        animate_links(anim, root["robot"], segs, fps)
    vis.set_animation(anim, play=True, repetitions=int(repetitions))
    side = compare is not None and layout == "side"
    set_camera(
        vis,
        target=(0.3, -0.75 if side else 0.0, 0.7),
        offset=(2.2, 1.5, 1.0) if side else (1.8, 1.2, 0.8),
    )
    return vis


# ---------------------------------------------------------------------------------------------
# optional live viewer
# ---------------------------------------------------------------------------------------------
class LiveViewer:
    """A live meshcat viewer (a local server in a subprocess), with a working ``close``.

    meshcat 0.3.2's ``Visualizer.close()`` calls a method its window does not have; this class
    terminates the server process itself and closes the ZeroMQ socket. Use it as a context
    manager::

        with LiveViewer() as live:
            print(live.url())           # open in a browser
            humanoid_scene(vis=live.vis)

    Nothing in the book needs it: chapters use the static pages of ``embed``.
    """

    def __init__(self):
        self.vis = Visualizer()  # starts meshcat's server subprocess on localhost
        self.proc = self.vis.window.server_proc

    def url(self) -> str:
        return self.vis.url()

    def close(self, timeout: float = 5.0) -> None:
        """Close the socket and terminate the server process (kill it if it does not exit)."""
        window = self.vis.window
        sock = getattr(window, "zmq_socket", None)
        if sock is not None and not sock.closed:
            sock.close(linger=0)
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=timeout)
            except Exception:
                self.proc.kill()
                self.proc.wait(timeout=timeout)
        for stream in (self.proc.stdout, self.proc.stderr) if self.proc is not None else ():
            if stream is not None:
                stream.close()

    def __enter__(self) -> LiveViewer:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
