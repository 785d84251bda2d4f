"""The rerun viewer, live and private: ``devdraw world --rerun serve`` listens on the loopback
interface only, prints the page to open, and that page, loaded in headless Chromium (Debian's
``chromium`` package; the test is skipped, saying so, where it is not installed), shows the
recording: the app starts (past rerun's "Loading Application Bundle… 100%"), connects, and draws
the robot's camera image. The last screenshot is kept in the test's folder."""

from __future__ import annotations

import base64
import io
import json
import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pymunk")
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(CHROMIUM is None, reason="needs headless Chromium (apt install chromium)"),
]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _listening(port: int) -> set[str]:
    """The local addresses (hex, as in /proc/net/tcp{,6}) listening on ``port``."""
    found = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            local, state = line.split()[1], line.split()[3]
            addr, p = local.rsplit(":", 1)
            if state == "0A" and int(p, 16) == port:  # 0A: LISTEN
                found.add(addr)
    return found


def _shows_a_camera_image(png: bytes) -> tuple[bool, int, float]:
    """Whether a screenshot holds a camera image rather than rerun's loading screen or an empty
    viewer: thousands of distinct colours and a share of saturated pixels (rerun's own UI is
    greys, one blue and a little orange)."""
    from PIL import Image

    rgb = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).reshape(-1, 3).astype(np.int32)
    colours = len(np.unique(rgb[:, 0] << 16 | rgb[:, 1] << 8 | rgb[:, 2]))
    saturated = float(np.mean(rgb.max(axis=1) - rgb.min(axis=1) > 60))
    return colours > 2000 and saturated > 0.02, colours, saturated


def test_world_serve_is_private_and_its_page_shows_the_recording_in_chromium(tmp_path: Path) -> None:
    # SIGINT at its default in the child (a background job may have inherited it ignored), so
    # that the Ctrl-C below reaches it.
    world = subprocess.Popen(
        [sys.executable, "-u", "-m", "devdraw.cli", "world", "--quick", "--rerun", "serve"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    chromium = None
    try:
        url = None
        assert world.stdout is not None
        watchdog = threading.Timer(180, world.kill)  # a silent, hung command ends the loop below
        watchdog.start()
        for line in world.stdout:
            m = re.search(r"open (http://\S+) in a browser", line)
            url = m.group(1) if m else url
            if "serving the recording" in line:
                break
        watchdog.cancel()
        assert url is not None and url.startswith("http://127.0.0.1:9090/?url=rerun%2Bhttp://127.0.0.1:9876/proxy"), url
        # private: both servers listen on the loopback address only (127.0.0.1 is 0100007F)
        assert _listening(9876) == {"0100007F"} and _listening(9090) == {"0100007F"}

        port = _free_port()
        chromium = subprocess.Popen(
            [
                CHROMIUM,
                "--headless=new",
                "--no-sandbox",
                "--enable-unsafe-swiftshader",
                "--use-angle=swiftshader",
                f"--remote-debugging-port={port}",
                f"--user-data-dir={tmp_path / 'profile'}",
                "--window-size=1280,800",
                "about:blank",
            ],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        pages = None
        for _ in range(150):
            try:
                pages = json.load(urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list", timeout=2))
                break
            except OSError:
                time.sleep(0.2)
        assert pages, "Chromium's DevTools endpoint did not come up"
        from support.cdp import DevTools

        page = DevTools(next(p for p in pages if p["type"] == "page")["webSocketDebuggerUrl"])
        page.send("Page.enable")
        page.send("Page.navigate", {"url": url})
        shown, png, measure = False, b"", (0, 0.0)
        deadline = time.monotonic() + 150  # the wasm app compiles on a software rasterizer: tens of seconds
        while not shown and time.monotonic() < deadline:
            time.sleep(3)
            png = base64.b64decode(page.send("Page.captureScreenshot", {"format": "png"})["data"])
            shown, *rest = _shows_a_camera_image(png)
            measure = (int(rest[0]), float(rest[1]))
        page.close()
        (tmp_path / "viewer.png").write_bytes(png)
        artifacts = os.environ.get("DEVDRAW_ARTIFACTS")
        if artifacts:
            Path(artifacts).mkdir(parents=True, exist_ok=True)
            shutil.copy(tmp_path / "viewer.png", Path(artifacts) / "rerun_web_viewer.png")
        assert shown, (
            f"the page never showed the camera image ({measure[0]} colours, {measure[1]:.1%} saturated); "
            f"see {tmp_path / 'viewer.png'}"
        )
    finally:
        if chromium is not None:
            chromium.terminate()
            try:
                chromium.wait(timeout=30)
            except subprocess.TimeoutExpired:
                chromium.kill()
                chromium.wait()
        world.send_signal(signal.SIGINT)
        try:
            world.wait(timeout=30)
        except subprocess.TimeoutExpired:
            world.kill()
            world.wait()
    err = world.stderr.read() if world.stderr else ""
    for f in (world.stdout, world.stderr):
        if f is not None:
            f.close()
    assert world.returncode == 0, err
    deadline = time.monotonic() + 10
    while (_listening(9876) or _listening(9090)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _listening(9876) == set() and _listening(9090) == set()  # the server went with the command
