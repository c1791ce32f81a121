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
