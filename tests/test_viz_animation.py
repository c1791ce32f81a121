import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402
from matplotlib.animation import FuncAnimation  # noqa: E402

from seqbook.viz.animation import offline_html, offline_jshtml  # noqa: E402


def test_matplotlib_player_html_has_no_external_resources():
    fig, ax = plt.subplots()
    (line,) = ax.plot([], [])
    anim = FuncAnimation(fig, lambda k: line.set_data([0, k], [0, k]) or [line], frames=3)
    raw = anim.to_jshtml()
    html = offline_jshtml(anim)
    plt.close(fig)
    assert "font-awesome" in raw  # what matplotlib does on its own
    assert "font-awesome" not in html and not re.search(r"https?://", html)
    assert "▶" in html and "⏸" in html and 'class="fa' not in html


def test_leftover_external_resources_are_refused():
    with pytest.raises(ValueError, match="external resource"):
        offline_html('<script src="https://cdn.example/x.js"></script>')


def test_progress_bar_counts_the_frames_and_the_html_is_the_same_player(capsys):
    fig, ax = plt.subplots()
    (line,) = ax.plot([], [])
    anim = FuncAnimation(fig, lambda k: line.set_data([0, k], [0, k]) or [line], frames=4)
    quiet = offline_jshtml(anim)
    assert capsys.readouterr().err == ""
    loud = offline_jshtml(anim, progress=True, desc="test frames")
    plt.close(fig)
    err = capsys.readouterr().err
    assert "test frames" in err and "4/4" in err
    # the same frames and player as to_jshtml writes (ids differ: they are random)
    assert loud.count("data:image/png") == quiet.count("data:image/png") == 4
    assert "font-awesome" not in loud and "▶" in loud
    with pytest.raises(TypeError, match="unexpected keyword"):
        offline_jshtml(anim, progress=True, fsp=10)
