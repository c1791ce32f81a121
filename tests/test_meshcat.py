"""meshcat scenes as static HTML: offline, no server, the recorded objects and animation inside."""

from __future__ import annotations

import base64
import re
import socket
import subprocess

import numpy as np
import pytest
import umsgpack

from seqbook.config import rng
from seqbook.robots import humanoid as H
from seqbook.robots import puma560 as P
from seqbook.tasks import tutor
from seqbook.viz import meshcat as mv


@pytest.fixture
def no_server(monkeypatch):
    """Fail loudly if anything spawns a process, binds/connects a socket or opens ZeroMQ."""
    import zmq

    def refuse(what):
        def inner(*args, **kwargs):
            raise AssertionError(f"static meshcat output must not {what}")

        return inner

    monkeypatch.setattr(subprocess.Popen, "__init__", refuse("spawn a subprocess"))
    monkeypatch.setattr(socket.socket, "bind", refuse("bind a socket"))
    monkeypatch.setattr(socket.socket, "connect", refuse("connect a socket"))
    monkeypatch.setattr(zmq.Context, "socket", refuse("open a ZeroMQ socket"))


def _commands(html: str) -> list[dict]:
    """Decode the commands embedded in a static page."""
    blobs = re.findall(r'fetch\("data:application/octet-binary;base64,([A-Za-z0-9+/=]+)"\)', html)
    return [umsgpack.unpackb(base64.b64decode(b)) for b in blobs]


def _external_urls(html: str) -> list[str]:
    urls = re.findall(r"https?://[^\s\"'<>)]+", html)
    # XML namespace identifiers inside three.js are names, never fetched
    return [u for u in urls if not u.startswith("http://www.w3.org/")]


def _demo():
    d = tutor.demonstrate(["approach", "grasp", "lift", "put_down", "release", "home"], rng(0))
    return H.unscale_joints(d.sense), d.obj_pos


def test_static_humanoid_animation_is_offline_and_complete(no_server):
    q, obj = _demo()
    q_gen = q + 0.02  # a second trajectory to compare
    vis = mv.animate_humanoid(q, obj_pos=obj, compare=q_gen, compare_obj_pos=obj, layout="side")
    html = mv.static_html(vis)
    assert _external_urls(html) == []
    assert not re.search(r"""(src|href)\s*=\s*["'](?!data:)""", html)  # nothing loaded from outside
    assert "MeshCat.Viewer" in html and len(html) < 1_300_000
    cmds = _commands(html)
    paths = {c["path"] for c in cmds if c["type"] == "set_object"}
    S = len(H.SEGMENT_NAMES)
    for who in ("teach", "gen"):
        assert {f"/meshcat/humanoid/{who}/robot/link{i:02d}" for i in range(S)} <= paths
        assert f"/meshcat/humanoid/{who}/object" in paths
        assert f"/meshcat/humanoid/{who}/table/top" in paths
    anims = [c for c in cmds if c["type"] == "set_animation"]
    assert len(anims) == 1
    clips = {a["path"]: a["clip"] for a in anims[0]["animations"]}
    assert len(clips) == 2 * (S + 1)  # every link and the object of both robots
    clip = clips[f"/meshcat/humanoid/teach/robot/link{S - 1:02d}"]
    tracks = {t["name"]: t["keys"] for t in clip["tracks"]}
    assert len(tracks[".position"]) == q.shape[0] and clip["fps"] == 10.0
    # the animated right-forearm cylinder spans the forearm at every 10th frame
    seg = H.segments(q)[:, S - 1]
    h = [
        c
        for c in cmds
        if c["type"] == "set_object" and c["path"].endswith(f"teach/robot/link{S - 1:02d}")
    ]
    half = h[0]["object"]["geometries"][0]["height"] / 2
    for t in range(0, q.shape[0], 10):
        centre = np.array(tracks[".position"][t]["value"])
        x, y, z, w = tracks[".quaternion"][t]["value"]
        axis = np.array([2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x)])
        np.testing.assert_allclose(centre - half * axis, seg[t, 0], atol=1e-9)
        np.testing.assert_allclose(centre + half * axis, seg[t, 1], atol=1e-9)
    obj_keys = {t["name"]: t["keys"] for t in clips["/meshcat/humanoid/teach/object"]["tracks"]}
    np.testing.assert_allclose([k["value"] for k in obj_keys[".position"]], obj)


def test_still_scenes_place_links_at_the_segments(no_server):
    for vis, seg in (
        (mv.puma_scene(P.qn), P.segments(P.qn)),
        (mv.humanoid_scene(obj="ball"), None),
    ):
        cmds = _commands(mv.static_html(vis))
        links = [c for c in cmds if c["type"] == "set_transform" and "/robot/link" in c["path"]]
        assert links
        if seg is not None:
            assert len(links) == seg.shape[0]
            for c in links:
                i = int(c["path"][-2:])
                M = np.array(c["matrix"]).reshape(4, 4).T
                geo = next(o for o in cmds if o["type"] == "set_object" and o["path"] == c["path"])
                half = geo["object"]["geometries"][0]["height"] / 2
                np.testing.assert_allclose(M[:3, 3] - half * M[:3, 1], seg[i, 0], atol=1e-9)
                np.testing.assert_allclose(M[:3, 3] + half * M[:3, 1], seg[i, 1], atol=1e-9)
                np.testing.assert_allclose(M[:3, :3] @ M[:3, :3].T, np.eye(3), atol=1e-12)
        else:
            types = [
                o["object"]["geometries"][0]["type"] for o in cmds if o["type"] == "set_object"
            ]
            assert "SphereGeometry" in types and "BoxGeometry" in types


def test_page_is_what_meshcats_server_would_send(no_server):
    """Same commands through meshcat's own tree logic give the same commands in the page,
    and the viewer bundle is inlined verbatim."""
    import os

    import meshcat

    vis = mv.puma_scene(P.qr)
    html = mv.static_html(vis)
    js = open(
        os.path.join(os.path.dirname(meshcat.__file__), "viewer", "dist", "main.min.js")
    ).read()
    assert js in html

    # as in the server's scene tree, drawing again at the same paths replaces the objects
    def n_objects(page):
        return sum(c["type"] == "set_object" for c in _commands(page))

    n = n_objects(html)
    mv.puma_scene(P.qr, vis=vis)
    assert n_objects(mv.static_html(vis)) == n == len(P.SEGMENT_NAMES)


def test_embed_and_save(no_server, tmp_path):
    vis = mv.animate_puma(np.linspace(P.qz, P.qr, 20))
    out = mv.embed(vis, height=300)
    assert "<iframe srcdoc=" in out.data and "height: 300px" in out.data
    assert _external_urls(out.data) == []
    path = mv.save_html(vis, tmp_path / "puma.html")
    text = path.read_text(encoding="utf-8")
    assert text == mv.static_html(vis)
    assert any(c["type"] == "set_animation" for c in _commands(text))


def test_bad_input(no_server):
    with pytest.raises(ValueError, match=r"\(\.\.\., 10\)"):
        mv.animate_humanoid(np.zeros((5, 8)))
    with pytest.raises(ValueError, match="layout"):
        mv.animate_puma(np.zeros((3, 6)), compare=np.zeros((3, 6)), layout="grid")
    with pytest.raises(ValueError, match="object positions"):
        mv.animate_humanoid(np.zeros((5, 10)), obj_pos=np.zeros((4, 3)))
    with pytest.raises(ValueError, match="height"):
        mv.embed(mv.new_visualizer(), height=10)
    with pytest.raises(ValueError, match="rigid"):
        seg = np.zeros((2, 1, 2, 3))
        seg[0, 0, 1] = [0, 0, 1]
        seg[1, 0, 1] = [0, 0, 2]
        mv.animate_links(mv.Animation(), mv.new_visualizer(), seg)
    with pytest.raises(RuntimeError, match="no server"):
        mv.new_visualizer().open()


def test_live_viewer_shuts_its_server_down():
    """The optional live viewer starts meshcat's server on localhost and really stops it."""
    live = mv.LiveViewer()
    try:
        assert live.proc.poll() is None
        assert live.url().startswith("http://127.0.0.1:")
        mv.humanoid_scene(vis=live.vis)  # commands go to the live server
    finally:
        live.close()
    assert live.proc.poll() is not None
