"""Matplotlib animations as self-contained HTML that plays offline.

``FuncAnimation.to_jshtml()`` links the Font Awesome style sheet from a CDN for its player's
button icons; offline (as this book runs) the buttons would show no icons. :func:`offline_jshtml`
removes that link and draws the icons with plain Unicode symbols instead, so the player works in a
saved notebook without a network.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path
from tempfile import TemporaryDirectory

_LINK = re.compile(r'<link rel="stylesheet"\s+href="https?://[^"]*font-awesome[^"]*"\s*/?>')
# Font Awesome classes used by matplotlib's HTML player -> a Unicode symbol
_ICONS = {
    "fa fa-minus": "−",
    "fa fa-plus": "+",
    "fa fa-fast-backward": "⏮",
    "fa fa-step-backward": "⏴",
    "fa fa-play fa-flip-horizontal": "◀",
    "fa fa-pause": "⏸",
    "fa fa-play": "▶",
    "fa fa-step-forward": "⏵",
    "fa fa-fast-forward": "⏭",
}


def offline_html(html: str) -> str:
    """Make matplotlib's JavaScript-player HTML independent of the network (see module doc)."""
    html = _LINK.sub("", html)
    for cls, symbol in _ICONS.items():
        html = html.replace(f'<i class="{cls}"></i>', symbol)
    if re.search(r'(src|href)="https?://', html):
        raise ValueError("the animation HTML still references an external resource")
    return html


def offline_jshtml(anim, *, progress: bool = False, desc: str = "frames", **kwargs) -> str:
    """``anim.to_jshtml(**kwargs)`` made to play offline (no external style sheet or icons).

    Rendering costs about a third of a second per frame, so an animation of tens of frames runs
    for several seconds; with ``progress=True`` a tqdm bar on stderr counts the frames (the
    output is that of ``to_jshtml``, written by the same ``HTMLWriter``).
    """
    if not progress:
        return offline_html(anim.to_jshtml(**kwargs))
    from matplotlib.animation import HTMLWriter
    from tqdm.auto import tqdm

    unknown = set(kwargs) - {"fps", "embed_frames", "default_mode"}
    if unknown:
        raise TypeError(f"offline_jshtml got unexpected keyword(s) {sorted(unknown)}; "
                        "to_jshtml takes fps, embed_frames, default_mode")  # fmt: skip
    fps = kwargs.get("fps")
    if fps is None and hasattr(anim, "_interval"):  # as to_jshtml: fps from the interval
        fps = 1000 / anim._interval
    mode = kwargs.get("default_mode")
    if mode is None:
        mode = "loop" if getattr(anim, "_repeat", False) else "once"
    writer = HTMLWriter(fps=fps, embed_frames=kwargs.get("embed_frames", True), default_mode=mode)
    bar = tqdm(desc=desc, unit="frame", file=sys.stderr, leave=False)

    def tick(i: int, n: int) -> None:
        if bar.total != n:
            bar.total = n
        bar.update(i + 1 - bar.n)
        if i + 1 == n:  # tqdm skips redraws within mininterval: always show the last frame count
            bar.refresh()

    try:
        with TemporaryDirectory() as tmp:
            path = Path(tmp, "animation.html")
            anim.save(str(path), writer=writer, progress_callback=tick)
            html = path.read_text()
    finally:
        bar.close()
    return offline_html(html)
