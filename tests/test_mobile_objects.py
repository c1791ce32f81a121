"""The objects scene (Tani 2014, Sec. III-B): tutors, events, observations; and the drawings."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt
import numpy as np
import pytest

from seqbook.robots.mobile import RobotSpec, make_maze
from seqbook.robots.mobile_objects import (
    BEHAVIOURS,
    COLOURS,
    OBSERVATION_NAMES,
    PLACES,
    ObjectsScene,
    ObjectsWorld,
    observation_bounds,
    run_objects,
    tutor,
)
from seqbook.viz.mobile import animate_maze, animate_objects, draw_maze, draw_objects_scene

SCENE = ObjectsScene()
STEPS = 160  # 8 s


@pytest.fixture(scope="module")
def episodes():
    return {
        (b, t): run_objects(tutor(b, t, SCENE), STEPS, SCENE) for b in BEHAVIOURS for t in PLACES
    }


@pytest.mark.parametrize("behaviour", BEHAVIOURS)
@pytest.mark.parametrize("place", PLACES)
def test_tutor_succeeds_as_judged_by_the_events(episodes, behaviour, place):
    ev = episodes[(behaviour, place)]["events"]
    colour = SCENE.colours[PLACES.index(place)]
    expected = {"point": "pointed", "push": "pushed", "hit": "struck"}[behaviour]
    for kind in ("pointed", "pushed", "struck"):
        assert ev[kind] == ({colour} if kind == expected else set()), (kind, ev)
    # the other two objects stay where they were
    others = [i for i in range(3) if i != PLACES.index(place)]
    assert np.all(ev["displacement"][others] < 1e-6)


def test_event_measures(episodes):
    ev = episodes[("push", "centre")]["events"]
    assert ev["body_contact"][1] and ev["displacement"][1] > 0.15
    ev = episodes[("hit", "left")]["events"]
    assert not ev["body_contact"][0]  # the body never touched the object it hit
    assert ev["strike_rate"][0] >= SCENE.hit_rate
    ev = episodes[("point", "right")]["events"]
    assert ev["pointed_seconds"][2] >= 3.0 and ev["displacement"].max() < 1e-9


def test_observations_have_26_numbers_and_see_the_colours(episodes):
    obs = episodes[("point", "centre")]["observations"]
    assert obs.shape == (STEPS + 1, 26) and len(OBSERVATION_NAMES) == 26
    cam = obs[0, :21].reshape(7, 3)
    # from home: red in a left sector, blue in the middle one, green in a right one
    assert cam[3, COLOURS.index("blue")] > 0.3
    assert cam[:3, COLOURS.index("red")].sum() > 0 and cam[4:, COLOURS.index("red")].sum() == 0
    assert cam[4:, COLOURS.index("green")].sum() > 0 and cam[:3, COLOURS.index("green")].sum() == 0
    lo, hi = observation_bounds(SCENE)
    for ep in episodes.values():
        o = ep["observations"]
        assert np.all(o[:, :25] >= lo[:25] - 1e-9) and np.all(o[:, :25] <= hi[:25] + 1e-9)
    # pushing loads the wheels, hitting loads the arm
    push, point = episodes[("push", "left")]["observations"], episodes[("point", "left")]
    assert np.abs(push[:, 21]).max() > 3 * np.abs(point["observations"][:, 21]).max()
    hit = episodes[("hit", "left")]["observations"]
    assert np.abs(hit[:, 22]).max() > 2 * np.abs(point["observations"][:, 22]).max()
    # the arm angle readout follows the arm: at rest pi, pointing 0
    assert abs(point["observations"][0, 25] - np.pi) < 1e-9
    assert abs(point["observations"][-1, 25]) < 0.02


def test_same_controller_same_episode():
    a = run_objects(tutor("hit", "green", SCENE), 120, SCENE)
    b = run_objects(tutor("hit", "green", SCENE), 120, SCENE)
    assert np.array_equal(a["poses"], b["poses"]) and np.array_equal(a["objects"], b["objects"])
    assert np.array_equal(a["observations"], b["observations"])


def test_colours_and_places_are_synonyms_for_the_default_layout():
    for place, colour in zip(PLACES, COLOURS):
        assert SCENE.object_index(place) == SCENE.object_index(colour)
    swapped = ObjectsScene(colours=("green", "red", "blue"))
    ev = run_objects(tutor("push", "red", swapped), STEPS, swapped)["events"]
    assert ev["pushed"] == {"red"} and ev["displacement"][1] > 0.15  # red is in the centre


def test_bad_input_raises():
    w = ObjectsWorld(SCENE)
    with pytest.raises(ValueError, match="finite"):
        w.step([np.nan, 0.0, 0.0])
    with pytest.raises(ValueError, match="arm rate"):
        w.step([0.0, 0.0, 100.0])
    with pytest.raises(ValueError, match="unknown object 'purple'"):
        tutor("push", "purple")
    with pytest.raises(ValueError, match="unknown behaviour"):
        tutor("kick", "red")
    with pytest.raises(ValueError, match="arena"):
        ObjectsWorld(SCENE, pose=[5.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="overlaps an object"):
        ObjectsWorld(SCENE, pose=[0.0, 0.6, 0.0])


def test_drawings_put_the_scene_on_the_axes():
    maze = make_maze()
    fig, (a1, a2) = plt.subplots(1, 2)
    draw_maze(a1, maze)
    assert len(a1.collections[0].get_segments()) == len(maze.walls)
    assert len(a1.texts) == 8 + 1  # goal labels and "home"
    res = run_objects(tutor("push", "left", SCENE), 20, SCENE)
    draw_objects_scene(a2, SCENE, res["poses"][-1], res["arm_angle"][-1], res["objects"][-1])
    assert len(a2.patches) >= 1 + 3 + 1  # arena, objects, robot
    plt.close(fig)
    html = animate_objects(SCENE, res, max_frames=3)
    assert "<script" in html and html.count("data:image/png") >= 3
    poses = np.tile(maze.home, (5, 2, 1))
    html = animate_maze(maze, poses, RobotSpec(), np.zeros((4, 2, 8)), max_frames=2)
    assert "<script" in html and html.count("data:image/png") == 2


def _centre_camera(scene, err_deg):
    w = ObjectsWorld(scene, pose=np.array([0.0, 0.0, np.pi / 2 + np.deg2rad(err_deg)]))
    return w.camera().reshape(7, 3)[:, COLOURS.index("blue")]


def test_the_box_camera_cannot_tell_small_heading_errors_and_the_triangle_one_can():
    """Box sectors: ±3° look alike (the arm points within ±3.8°); triangle fields tell the side."""
    box = SCENE
    assert np.array_equal(_centre_camera(box, -3.0), _centre_camera(box, 3.0))
    assert np.array_equal(_centre_camera(box, -4.5), _centre_camera(box, -1.0))
    tri = ObjectsScene(camera_tuning="triangle", rays_per_sector=15)
    left, right = _centre_camera(tri, 3.0), _centre_camera(tri, -3.0)
    # heading turned left (+3°): the object drifts into the right-hand neighbour sector (4)
    assert left[4] > left[2] + 0.03 and right[2] > right[4] + 0.03
    assert _centre_camera(tri, 0.0)[3] > _centre_camera(tri, 3.0)[3] > _centre_camera(tri, 6.0)[3]
    w = tri.sector_weights()
    assert w.shape == (7, 105) and np.allclose(w.sum(axis=1), 1.0)
    assert np.allclose(box.sector_weights().sum(axis=1), 1.0)
    obs = ObjectsWorld(tri).observe()
    lo, hi = observation_bounds(tri)
    assert obs.shape == (26,) and np.all(obs[:21] >= lo[:21]) and np.all(obs[:21] <= hi[:21])
    with pytest.raises(ValueError, match="camera_tuning"):
        ObjectsScene(camera_tuning="gauss")
    with pytest.raises(ValueError, match="rays_per_sector"):
        ObjectsScene(rays_per_sector=0)
