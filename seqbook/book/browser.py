"""A small client for headless Chromium over the DevTools protocol (for checking the book).

It drives the system's ``chromium`` (Debian: ``apt-get install chromium``; no browser download):
open a page, wait for a condition, evaluate JavaScript, take a screenshot, and collect console
errors, uncaught exceptions and failed loads. WebGL runs on SwiftShader, Chromium's software
renderer, so the meshcat scenes draw on a machine without a GPU. By default the browser is offline:
no host name but 127.0.0.1 resolves, so a page that needs the network shows it as a failed load.
"""

from __future__ import annotations

import base64
import io
import json
import os
import shutil
import subprocess
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

INSTALL_HINT = "apt-get install -y chromium"
_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")


def find_chromium() -> str | None:
    """The path of a Chromium executable (``$SEQBOOK_CHROMIUM`` first), or ``None``."""
    env = os.environ.get("SEQBOOK_CHROMIUM")
    if env:
        return env if Path(env).is_file() else shutil.which(env)
    for name in _NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


class BrowserError(RuntimeError):
    """Chromium did not start, a DevTools call failed, or a wait timed out."""


class Chromium:
    """A headless Chromium process; use as a context manager.

    >>> with Chromium() as browser:                                        # doctest: +SKIP
    ...     page = browser.new_page()
    ...     page.goto("http://127.0.0.1:8000/index.html")
    """

    def __init__(
        self,
        executable: str | None = None,
        *,
        width: int = 1280,
        height: int = 1000,
        offline: bool = True,
    ):
        self.offline = bool(offline)
        self.executable = executable or find_chromium()
        if self.executable is None:
            raise BrowserError(f"no chromium found; install it with: {INSTALL_HINT}")
        self.width, self.height = int(width), int(height)
        self.proc = None
        self.port = None
        self._profile = None
        self._pages: list[Page] = []

    def __enter__(self) -> Chromium:
        self.start()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def start(self, timeout: float = 60.0) -> None:
        self._profile = tempfile.mkdtemp(prefix="seqbook-chromium-")
        self._log = open(Path(self._profile) / "stderr.log", "wb")  # noqa: SIM115
        args = [
            self.executable,
            "--headless=new",
            "--no-sandbox",  # CI runs as root
            "--use-angle=swiftshader",
            "--enable-unsafe-swiftshader",
            "--ignore-gpu-blocklist",
            "--remote-debugging-address=127.0.0.1",
            "--remote-debugging-port=0",
            "--remote-allow-origins=*",
            f"--user-data-dir={self._profile}",
            f"--window-size={self.width},{self.height}",
            "--no-first-run",
            "--no-default-browser-check",
            "--disable-extensions",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-default-apps",
            "--disable-features=Translate,MediaRouter,OptimizationHints",
            "about:blank",
        ]
        if self.offline:  # the network is off: every host but this machine fails to resolve
            args.insert(-1, "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1")
            args.insert(-1, "--proxy-server=direct://")
        self.proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=self._log)
        port_file = Path(self._profile) / "DevToolsActivePort"
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            if self.proc.poll() is not None:
                raise BrowserError(f"chromium exited with {self.proc.returncode}: {self.stderr()}")
            if port_file.is_file():
                lines = port_file.read_text().split()
                if lines:
                    self.port = int(lines[0])
                    return
            time.sleep(0.1)
        self.close()
        raise BrowserError(f"chromium did not open its DevTools port in {timeout} s")

    def stderr(self) -> str:
        try:
            return (Path(self._profile) / "stderr.log").read_text(errors="replace")[-2000:]
        except OSError:
            return ""

    def _http(self, path: str, method: str = "GET"):
        req = urllib.request.Request(f"http://127.0.0.1:{self.port}{path}", method=method)
        with urllib.request.urlopen(req, timeout=30) as r:
            return json.loads(r.read().decode())

    def new_page(self) -> Page:
        """A new tab (about:blank) with console, exception and log capture on."""
        target = self._http("/json/new?about:blank", method="PUT")
        page = Page(target["webSocketDebuggerUrl"], self.width, self.height)
        self._pages.append(page)
        return page

    def close(self) -> None:
        for page in self._pages:
            page.close()
        self._pages = []
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(10)
        self.proc = None
        if getattr(self, "_log", None) is not None:
            self._log.close()
            self._log = None
        if self._profile:
            shutil.rmtree(self._profile, ignore_errors=True)
            self._profile = None


class Page:
    """One tab, driven over its DevTools websocket."""

    def __init__(self, ws_url: str, width: int, height: int):
        import websocket  # websocket-client, a dependency of jupyter_server

        self.ws = websocket.create_connection(ws_url, timeout=60, suppress_origin=True)
        self._id = 0
        self.events: list[dict] = []
        for domain in ("Page", "Runtime", "Log"):
            self.send(f"{domain}.enable")
        self.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
        )

    def send(self, method: str, params: dict | None = None, timeout: float = 60.0) -> dict:
        """Call a DevTools method and return its result (events that arrive meanwhile are kept)."""
        self._id += 1
        my_id = self._id
        self.ws.send(json.dumps({"id": my_id, "method": method, "params": params or {}}))
        t_end = time.monotonic() + timeout
        while True:
            self.ws.settimeout(max(0.1, t_end - time.monotonic()))
            try:
                msg = json.loads(self.ws.recv())
            except Exception as exc:  # websocket timeout or closed connection
                raise BrowserError(f"{method}: no answer from chromium ({exc})") from exc
            if msg.get("id") == my_id:
                if "error" in msg:
                    raise BrowserError(f"{method}: {msg['error']}")
                return msg.get("result", {})
            if "method" in msg:
                self.events.append(msg)
            if time.monotonic() > t_end:
                raise BrowserError(f"{method}: timed out after {timeout} s")

    def goto(self, url: str, timeout: float = 60.0) -> None:
        """Navigate and wait for the load event."""
        n0 = len(self.events)
        self.send("Page.navigate", {"url": url})
        t_end = time.monotonic() + timeout
        while time.monotonic() < t_end:
            if any(e["method"] == "Page.loadEventFired" for e in self.events[n0:]):
                return
            self.evaluate("1")  # pumps events
            time.sleep(0.1)
        raise BrowserError(f"{url} did not finish loading in {timeout} s")

    def evaluate(self, expression: str, *, await_promise: bool = False, timeout: float = 60.0):
        """The value of a JavaScript expression (JSON-serialisable values only)."""
        res = self.send(
            "Runtime.evaluate",
            {"expression": expression, "returnByValue": True, "awaitPromise": await_promise},
            timeout=timeout,
        )
        if "exceptionDetails" in res:
            d = res["exceptionDetails"]
            text = d.get("exception", {}).get("description") or d.get("text")
            raise BrowserError(f"JavaScript raised: {text}")
        return res.get("result", {}).get("value")

    def wait_for(self, expression: str, timeout: float = 60.0, interval: float = 0.25):
        """Poll ``expression`` until it is truthy; returns its value."""
        t_end = time.monotonic() + timeout
        value = None
        while time.monotonic() < t_end:
            try:
                value = self.evaluate(expression)
            except BrowserError:
                value = None
            if value:
                return value
            time.sleep(interval)
        raise BrowserError(f"timed out after {timeout} s waiting for: {expression}")

    def screenshot(self, clip: dict | None = None) -> bytes:
        """A PNG of the viewport, or of ``clip`` = {x, y, width, height} in page pixels."""
        params = {"format": "png", "captureBeyondViewport": clip is not None}
        if clip is not None:
            params["clip"] = {**clip, "scale": 1}
        return base64.b64decode(self.send("Page.captureScreenshot", params)["data"])

    def errors(self) -> list[str]:
        """Console errors, uncaught exceptions and failed loads seen so far."""
        out = []
        for e in self.events:
            m, p = e["method"], e.get("params", {})
            if m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                args = " ".join(str(a.get("value", a.get("description", ""))) for a in p["args"])
                out.append(f"console.{p['type']}: {args}")
            elif m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append(
                    "exception: " + str(d.get("exception", {}).get("description") or d.get("text"))
                )
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                entry = p["entry"]
                out.append(
                    f"log ({entry.get('source')}): {entry.get('text')} {entry.get('url', '')}"
                )
        return out

    def close(self) -> None:
        try:
            self.ws.close()
        except Exception:  # the browser may be gone already
            pass


def png_pixels(png: bytes) -> np.ndarray:
    """An RGB(A) float array of a PNG image (decoded by matplotlib)."""
    import matplotlib.image

    return matplotlib.image.imread(io.BytesIO(png), format="png")


def blankness(png: bytes) -> dict:
    """How much a picture shows: the share of pixels off its most common colour, and colours used.

    A canvas that WebGL failed to draw is one flat colour (share 0, one colour).
    """
    img = png_pixels(png)[..., :3]
    q = np.round(img.reshape(-1, 3) * 255).astype(np.int64)
    codes = (q[:, 0] << 16) | (q[:, 1] << 8) | q[:, 2]
    values, counts = np.unique(codes, return_counts=True)
    mode = values[np.argmax(counts)]
    return {
        "off_mode_share": float(np.mean(codes != mode)),
        "n_colours": int(values.size),
        "std": float(img.std()),
    }
