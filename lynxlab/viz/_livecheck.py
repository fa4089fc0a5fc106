"""Harnesses for checking the 3D viewer in a real browser (tests and benchmarks only).

- :func:`static_site`: a tiny offline site (one page of embeds plus the viewer asset
  where the Sphinx extension would put it) served on 127.0.0.1;
- :class:`LabSession`: a JupyterLab on 127.0.0.1 (own config/runtime/settings dirs,
  token, app exposed to the page) with one notebook, driven by headless Chromium, to
  run cells one at a time and time ``set_pose`` -> changed picture.
"""

from __future__ import annotations

import contextlib
import functools
import http.server
import io
import json
import os
import secrets
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import urllib.request
from pathlib import Path

from ._cdp import Chromium
from .static_embed import ASSET_NAME, viewer_js

BOX_JS = "document.querySelectorAll('.lynxlab-meshcat')"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def static_site(embeds: list[str], title: str = "lynxlab 3D test"):
    """Serve a page holding the HTML ``embeds`` and ``_static/<ASSET_NAME>``; yield its URL."""
    root = Path(tempfile.mkdtemp(prefix="lynxlab-site-"))
    asset = root / "_static" / ASSET_NAME
    asset.parent.mkdir(parents=True)
    asset.write_text(viewer_js(), encoding="utf-8")
    body = "\n".join(f"<section style='width:760px'>{e}</section>" for e in embeds)
    (root / "index.html").write_text(
        "<!DOCTYPE html><html><head><meta charset='utf-8'><link rel='icon' href='data:,'>"
        f"<title>{title}</title><script src='_static/{ASSET_NAME}'></script></head>"
        f"<body style='margin:8px'>{body}</body></html>", encoding="utf-8")

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), functools.partial(Quiet, directory=str(root)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/index.html"
    finally:
        server.shutdown()
        server.server_close()
        shutil.rmtree(root, ignore_errors=True)


def box_clip(browser: Chromium, index: int = 0) -> dict:
    r = browser.eval(f"(()=>{{const b={BOX_JS}[{index}].getBoundingClientRect();"
                     "return {x:b.left, y:b.top, width:b.width, height:b.height};})()")
    return {k: float(v) for k, v in r.items()}


def png_pixels(png: bytes):
    """PNG bytes -> (H, W, 3) uint8 array (Pillow)."""
    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


def arm_pixels(img) -> int:
    """Pixels of the arm's orange links: red well above blue (the sky and grid are blue/grey)."""
    import numpy as np

    r, g, b = (img[..., i].astype(int) for i in range(3))
    return int(np.count_nonzero((r > b + 70) & (r > 90) & (g > b)))


class LabSession:
    """JupyterLab on loopback with one notebook, opened in headless Chromium."""

    def __init__(self, cells: list[str], *, width: int = 1000, height: int = 900,
                 timeout: float = 120.0):
        import nbformat

        self.tmp = Path(tempfile.mkdtemp(prefix="lynxlab-lab-"))
        self.timeout = timeout
        nbdir = self.tmp / "nb"
        nbdir.mkdir()
        settings = self.tmp / "user-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        (settings / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False}))
        nb = nbformat.v4.new_notebook()
        nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                     "language": "python"}
        nb.cells = [nbformat.v4.new_code_cell(c) for c in cells]
        nbformat.write(nb, nbdir / "live.ipynb")
        self.port, self.token = free_port(), secrets.token_hex(16)
        #: in the environment of the server and its kernels (find_server_processes(marker))
        self.marker = f"LYNXLAB_TEST_MARKER=lab-{self.token}"
        env = dict(os.environ, LYNXLAB_TEST_MARKER=f"lab-{self.token}",
                   JUPYTER_CONFIG_DIR=str(self.tmp / "config"),
                   JUPYTER_RUNTIME_DIR=str(self.tmp / "runtime"),
                   JUPYTER_DATA_DIR=str(self.tmp / "data"),
                   JUPYTER_PATH=str(Path(sys.prefix) / "share" / "jupyter"))
        env.pop("LYNXLAB_3D_MODE", None)
        jupyter = Path(sys.executable).with_name("jupyter")
        self.log = open(self.tmp / "lab.log", "w")
        self.proc = subprocess.Popen(
            [str(jupyter), "lab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
             f"--port={self.port}", f"--IdentityProvider.token={self.token}",
             f"--ServerApp.root_dir={nbdir}", "--LabApp.expose_app_in_browser=True",
             f"--LabApp.user_settings_dir={self.tmp / 'user-settings'}"],
            env=env, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        self.base = f"http://127.0.0.1:{self.port}"
        self.browser = None
        try:
            self._wait_server()
            self.browser = Chromium(width, height, timeout=60)
            self.browser.goto(f"{self.base}/lab/tree/live.ipynb?token={self.token}")
            self.browser.wait_for(
                "(()=>{try{const w=Array.from(jupyterapp.shell.widgets('main'))"
                ".find(x => x.sessionContext); jupyterapp.shell.activateById(w.id);"
                "return w.sessionContext.session.kernel.status === 'idle' &&"
                " jupyterapp.shell.currentWidget === w}catch(e){return false}})()",
                timeout=timeout)
        except Exception:
            self.close()
            raise

    def _wait_server(self):
        deadline = time.monotonic() + self.timeout
        while time.monotonic() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("jupyter lab exited: " + (self.tmp / "lab.log").read_text())
            try:
                urllib.request.urlopen(f"{self.base}/api/status?token={self.token}", timeout=2)
                return
            except Exception:
                time.sleep(0.2)
        raise TimeoutError("jupyter lab did not start")

    def run_next_cell(self):
        """Run the active cell and select the next one (Shift+Enter)."""
        self.browser.eval("jupyterapp.commands.execute('notebook:run-cell-and-select-next')")

    def wait_idle(self, timeout: float = 60.0):
        self.browser.wait_for(
            "(()=>{const w=jupyterapp.shell.currentWidget;"
            "return w.sessionContext.session.kernel.status === 'idle'})()", timeout=timeout)

    def run_first_render(self, timeout: float = 90.0):
        """Run the active cell (the one that shows the arm) and wait for its first frame."""
        self.run_next_cell()
        self.browser.wait_for("(()=>{const x=document.querySelector('.lynxlab-meshcat-live');"
                              "return x && x.getAttribute('data-lynxlab-rendered-at')})()",
                              timeout=timeout)
        self.wait_idle()

    def kernel_id(self) -> str:
        return self.browser.eval("jupyterapp.shell.currentWidget.sessionContext.session"
                                 ".kernel.id")

    def close(self):
        if self.browser is not None:
            self.browser.close()
            self.browser = None
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGTERM)  # jupyter shuts its kernels down
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(timeout=10)
        self.log.close()
        shutil.rmtree(self.tmp, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
