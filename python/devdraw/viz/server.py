"""rerun's own server process, for a :class:`~devdraw.viz.viewer.Viewer` in mode ``"serve"``: the
executable the rerun-sdk wheel bundles, a port checked free, and waiting until the server listens."""

from __future__ import annotations

import importlib.util
import os
import socket
import subprocess
import sys
import time

from devdraw.errors import ConfigError


def _rerun_binary() -> str:
    """The rerun executable the rerun-sdk wheel bundles (``RERUN_CLI_PATH`` overrides it), run
    directly: ``python -m rerun`` is a wrapper process that would outlive a terminate."""
    if "RERUN_CLI_PATH" in os.environ:
        return os.environ["RERUN_CLI_PATH"]
    spec = importlib.util.find_spec("rerun_cli")
    if spec is None or spec.origin is None:
        raise ConfigError("rerun-sdk's rerun_cli package is missing: pip install rerun-sdk")
    exe = os.path.join(os.path.dirname(spec.origin), "rerun" + (".exe" if sys.platform.startswith("win") else ""))
    if not os.path.exists(exe):
        raise ConfigError(f"the rerun executable is missing from the rerun-sdk install ({exe})")
    return exe


def _check_free(host: str, port: int) -> None:
    """A :class:`ConfigError` when ``host:port`` is taken (by another rerun server, say)."""
    with socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET) as s:
        s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a port in TIME_WAIT is free
        try:
            s.bind((host, port))
        except OSError as e:
            raise ConfigError(
                f"port {port} on {host} is in use ({e.strerror}); is another rerun server running?"
            ) from None


def _wait_for_port(host: str, port: int, process: subprocess.Popen[bytes], *, timeout: float) -> bool:
    """Whether something accepts TCP connections on ``host:port`` before ``timeout`` seconds
    pass (False as soon as ``process`` has ended)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        try:
            with socket.create_connection((host, port), timeout=0.5):
                return True
        except OSError:
            time.sleep(0.1)
    return False
