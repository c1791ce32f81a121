"""Matplotlib animations as self-contained HTML that plays offline.

``FuncAnimation.to_jshtml()`` links the Font Awesome style sheet from a CDN for its player's
button icons; offline (as this book runs) the buttons would show no icons. :func:`offline_jshtml`
removes that link and draws the icons with plain Unicode symbols instead, so the player works in a
saved notebook without a network.
"""

from __future__ import annotations

import re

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


def offline_jshtml(anim, **kwargs) -> str:
    """``anim.to_jshtml(**kwargs)`` made to play offline (no external style sheet or icons)."""
    return offline_html(anim.to_jshtml(**kwargs))
