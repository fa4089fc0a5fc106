"""Browser harness for the acceptance tests and benchmarks (not part of the package).

Playwright (PyPI) drives Debian's headless ``/usr/bin/chromium`` (``executable_path``;
no browser download). The browser's network is limited to loopback: every other request
goes to a proxy on a closed loopback port, fails at once and is recorded as *blocked*,
so a page that needs the network fails its test instead of waiting for a CDN. (A proxy
rather than Playwright's request routing: routing disables the HTTP cache and costs a
round trip through the driver per request, about 0.7 s a page for the book.)

- :func:`chromium_path` -- the browser, or None;
- :class:`Browser` -- one Chromium; :meth:`Browser.page` opens a :class:`Page` that
  records console errors, uncaught exceptions and failed or blocked requests;
- :func:`serve_dir` -- a directory (a built book, a test site) served on 127.0.0.1;
- :func:`static_site` -- a one-page site of HTML embeds plus the 3D viewer asset;
- :class:`LabServer` -- JupyterLab on loopback serving a temp folder (one per test
  session: tests/conftest.py's ``lab_server``);
- :class:`LabSession` -- one notebook on a server, opened in Chromium, driven through
  ``window.jupyterapp`` (``--LabApp.expose_app_in_browser``);
- pixel helpers: :func:`png_pixels`, :func:`arm_pixels`, :func:`changed_pixels`,
  :func:`non_blank`.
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
import urllib.parse
import urllib.request
from pathlib import Path

#: flags this machine needs: no background network, software GL for WebGL
FLAGS = ("--disable-quic", "--no-first-run", "--disable-background-networking",
         "--disable-component-update", "--disable-sync", "--hide-scrollbars", "--mute-audio",
         "--use-angle=swiftshader", "--enable-unsafe-swiftshader")
LOOPBACK = ("127.0.0.1", "localhost", "[::1]", "::1")


def chromium_path() -> str | None:
    for cand in (os.environ.get("CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")):
        if cand and Path(cand).is_file():
            return cand
    return None


def require_chromium():
    """Module-level guard for browser tests: skip locally, fail in CI without Chromium."""
    import pytest

    if chromium_path() is None:
        if os.environ.get("CI"):
            raise RuntimeError("CI: headless Chromium is missing (.ci/install_browser.sh failed)")
        pytest.skip("chromium missing: run .ci/install_browser.sh", allow_module_level=True)
    pytest.importorskip("playwright")


def _is_loopback(url: str) -> bool:
    p = urllib.parse.urlsplit(url)
    if p.scheme in ("data", "blob", "about", "chrome-error"):
        return True
    return p.hostname in LOOPBACK or p.scheme == "file"


class Page:
    """A Playwright page that records what a reader's browser would complain about."""

    def __init__(self, context, page):
        self.context, self.page = context, page
        self.errors: list[str] = []  #: console errors and uncaught exceptions
        self.failed: list[str] = []  #: requests that failed or answered >= 400
        self.blocked: list[str] = []  #: requests to anything but loopback (aborted)
        page.on("console", self._console)
        page.on("pageerror", lambda exc: self.errors.append(f"uncaught: {exc}"))
        page.on("requestfailed", self._request_failed)
        page.on("response", self._response)

    def _console(self, msg):
        if msg.type in ("error", "assert"):
            loc = msg.location or {}
            self.errors.append(f"{msg.text} ({loc.get('url', '')}:{loc.get('lineNumber', '')})")

    def _request_failed(self, req):
        if not _is_loopback(req.url):
            self.blocked.append(req.url)
        # ERR_ABORTED is a cancellation (the harness navigated on, or the page dropped the
        # request); a missing file shows as an HTTP status >= 400 in _response instead
        elif "ERR_ABORTED" not in str(req.failure):
            self.failed.append(f"{req.url}: {req.failure}")

    def _response(self, resp):
        if resp.status >= 400:
            self.failed.append(f"{resp.url}: HTTP {resp.status}")

    # -- navigation and scripting -----------------------------------------------------
    def goto(self, url: str, wait: str = "load", timeout: float = 60.0):
        self.page.goto(url, wait_until=wait, timeout=timeout * 1000)

    def eval(self, expression: str):
        return self.page.evaluate(expression)

    def wait_for(self, expression: str, timeout: float = 30.0, interval: float = 0.05):
        """Poll a JS expression until it is truthy; return its value."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.page.evaluate(expression)
            if value:
                return value
            self.page.wait_for_timeout(interval * 1000)
        raise TimeoutError(f"timed out waiting for: {expression}")

    def pump(self, seconds: float):
        """Let the page run (animations, events) for ``seconds``."""
        self.page.wait_for_timeout(seconds * 1000)

    def screenshot(self, clip: dict | None = None, path: str | Path | None = None,
                   full_page: bool = False) -> bytes:
        kw = {"clip": clip} if clip else {"full_page": full_page}
        data = self.page.screenshot(**kw)
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            Path(path).write_bytes(data)
        return data

    def box(self, selector: str, index: int = 0) -> dict:
        """Bounding box (page coordinates after scrolling it into view) of a match."""
        loc = self.page.locator(selector).nth(index)
        loc.scroll_into_view_if_needed()
        b = loc.bounding_box()
        if b is None:
            raise LookupError(f"{selector}[{index}] is not visible")
        return b

    def console_errors(self) -> list[str]:
        return list(self.errors)

    def close(self):
        self.context.close()


_PLAYWRIGHT = None


def _playwright():
    """The process's one Playwright driver (its sync API allows only one at a time, and a
    session-scoped JupyterLab browser lives beside the tests' own): started on first use,
    stopped at exit."""
    global _PLAYWRIGHT
    if _PLAYWRIGHT is None:
        import atexit

        from playwright.sync_api import sync_playwright

        _PLAYWRIGHT = sync_playwright().start()
        atexit.register(_PLAYWRIGHT.stop)
    return _PLAYWRIGHT


class Browser:
    """One headless Chromium (Playwright, Debian's binary). Use as a context manager."""

    def __init__(self):
        exe = chromium_path()
        if exe is None:
            raise FileNotFoundError("chromium not found (run .ci/install_browser.sh)")
        # a proxy on a port nobody listens on: every non-loopback request fails at once
        self.browser = _playwright().chromium.launch(
            executable_path=exe, headless=True, args=list(FLAGS),
            proxy={"server": f"http://127.0.0.1:{_closed_port()}",
                   "bypass": "127.0.0.1,localhost,[::1]"})

    def page(self, width: int = 1200, height: int = 900) -> Page:
        """A new page in its own context (only loopback is reachable, see the module doc)."""
        ctx = self.browser.new_context(viewport={"width": width, "height": height},
                                       device_scale_factor=1, service_workers="block")
        return Page(ctx, ctx.new_page())

    def close(self):
        with contextlib.suppress(Exception):
            self.browser.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _closed_port() -> int:
    """A loopback port with nothing listening (bound, then released)."""
    return free_port()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def serve_dir(root: str | Path):
    """Serve ``root`` on 127.0.0.1 (a thread); yield the base URL (ending in /)."""

    class Quiet(http.server.SimpleHTTPRequestHandler):
        # keep-alive and a cache lifetime, as a real web server gives a hosted book: the
        # browser then fetches the theme and MathJax once per test session, not per page
        protocol_version = "HTTP/1.1"

        def end_headers(self):
            self.send_header("Cache-Control", "max-age=3600")
            super().end_headers()

        def log_message(self, *args):
            pass

    class Server(http.server.ThreadingHTTPServer):
        daemon_threads = True

        def handle_error(self, request, client_address):
            pass  # a page the browser left mid-download (broken pipe) is not an error

    server = Server(("127.0.0.1", 0), functools.partial(Quiet, directory=str(root)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}/"
    finally:
        server.shutdown()
        server.server_close()


@contextlib.contextmanager
def static_site(embeds: list[str], title: str = "lynxlab 3D test"):
    """Serve a page holding the HTML ``embeds`` and ``_static/<ASSET_NAME>``; yield its URL."""
    from lynxlab.viz.static_embed import ASSET_NAME, viewer_js

    root = Path(tempfile.mkdtemp(prefix="lynxlab-site-"))
    asset = root / "_static" / ASSET_NAME
    asset.parent.mkdir(parents=True)
    asset.write_text(viewer_js(), encoding="utf-8")
    body = "\n".join(f"<section style='width:760px'>{e}</section>" for e in embeds)
    (root / "index.html").write_text(
        "<!DOCTYPE html><html><head><meta charset='utf-8'><link rel='icon' href='data:,'>"
        f"<title>{title}</title><script src='_static/{ASSET_NAME}'></script></head>"
        f"<body style='margin:8px'>{body}</body></html>", encoding="utf-8")
    try:
        with serve_dir(root) as base:
            yield base + "index.html"
    finally:
        shutil.rmtree(root, ignore_errors=True)


# -- pixels -----------------------------------------------------------------------------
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


def changed_pixels(a, b, threshold: int = 60) -> int:
    import numpy as np

    return int(np.count_nonzero(np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > threshold))


def non_blank(img) -> dict:
    """Pixel statistics of a screenshot: share of non-white pixels, distinct colours, spread."""
    import numpy as np

    flat = img.reshape(-1, 3).astype(int)
    ink = np.any(flat < 235, axis=1)
    return {"ink": float(ink.mean()), "colours": int(len(np.unique(flat // 8, axis=0))),
            "std": float(flat.std())}


# -- JupyterLab -------------------------------------------------------------------------
#: JS: the first notebook panel of the page is active, with its kernel idle
_NOTEBOOK_READY = (
    "(()=>{try{const w=Array.from(jupyterapp.shell.widgets('main'))"
    ".find(x => x.sessionContext); jupyterapp.shell.activateById(w.id);"
    "return w.sessionContext.session.kernel.status === 'idle' &&"
    " jupyterapp.shell.currentWidget === w}catch(e){return false}})()")


class LabServer:
    """One JupyterLab server on loopback, serving the folder ``self.root`` (a temp dir).

    Tests that share one server (tests/conftest.py's session fixture ``lab_server``) each
    open their own notebook in their own subfolder (:class:`LabSession` with ``server=``),
    so the server's start-up is paid once per test session. ``self.marker`` is an
    environment entry that the server and all its kernels inherit (for finding their child
    processes); ``env`` adds variables to the server's environment. :meth:`browser` is one
    Chromium shared by the sessions on this server.
    """

    def __init__(self, *, env: dict | None = None, timeout: float = 120.0):
        self.tmp = Path(tempfile.mkdtemp(prefix="lynxlab-lab-"))
        self.root = self.tmp / "nb"
        self.root.mkdir()
        self.timeout = timeout
        settings = self.tmp / "user-settings" / "@jupyterlab" / "apputils-extension"
        settings.mkdir(parents=True)
        (settings / "notification.jupyterlab-settings").write_text(
            json.dumps({"fetchNews": "false", "checkForUpdates": False}))
        self.port, self.token = free_port(), secrets.token_hex(16)
        self.marker = f"LYNXLAB_TEST_MARKER=lab-{self.token}"
        full = dict(os.environ, LYNXLAB_TEST_MARKER=f"lab-{self.token}",
                    JUPYTER_CONFIG_DIR=str(self.tmp / "config"),
                    JUPYTER_RUNTIME_DIR=str(self.tmp / "runtime"),
                    JUPYTER_DATA_DIR=str(self.tmp / "data"),
                    JUPYTER_PATH=str(Path(sys.prefix) / "share" / "jupyter"))
        for var in ("LYNXLAB_3D_MODE", "LYNXLAB_OUTPUT", "MPLBACKEND"):  # a student's own shell
            full.pop(var, None)
        full.update(env or {})
        jupyter = Path(sys.executable).with_name("jupyter")
        self.log = open(self.tmp / "lab.log", "w")
        self.base = f"http://127.0.0.1:{self.port}"
        self._browser = None
        self.proc = subprocess.Popen(
            [str(jupyter), "lab", "--no-browser", "--allow-root", "--ip=127.0.0.1",
             f"--port={self.port}", f"--IdentityProvider.token={self.token}",
             f"--ServerApp.root_dir={self.root}", "--LabApp.expose_app_in_browser=True",
             f"--LabApp.user_settings_dir={self.tmp / 'user-settings'}",
             f"--LabApp.workspaces_dir={self.tmp / 'workspaces'}"],
            env=full, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True)
        try:
            self._wait()
        except Exception:
            self.close()
            raise

    def _wait(self):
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

    def api(self, path: str, method: str = "GET"):
        """Call the server's REST API; the decoded JSON answer (None when empty)."""
        req = urllib.request.Request(f"{self.base}/api/{path}", method=method,
                                     headers={"Authorization": f"token {self.token}"})
        with urllib.request.urlopen(req, timeout=30) as resp:
            body = resp.read()
        return json.loads(body) if body else None

    def shutdown_kernels(self, under: str = ""):
        """Shut down the sessions (and kernels) of the notebooks under folder ``under``."""
        for s in self.api("sessions"):
            if s.get("path", "").startswith(under):
                with contextlib.suppress(Exception):
                    self.api(f"sessions/{s['id']}", method="DELETE")

    def browser(self) -> Browser:
        if self._browser is None:
            self._browser = Browser()
        return self._browser

    def url(self, path: str) -> str:
        """The page that opens notebook ``path`` (relative to root) in a fresh workspace (no
        layout restored from an earlier page of this server)."""
        quoted = urllib.parse.quote(path)
        return (f"{self.base}/lab/workspaces/w{secrets.token_hex(6)}/tree/{quoted}"
                f"?reset&token={self.token}")

    def close(self):
        if self._browser is not None:
            self._browser.close()
            self._browser = None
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


class LabSession:
    """A notebook open in JupyterLab in headless Chromium.

    ``cells`` become the code cells of a new notebook ``live.ipynb``; or ``notebook`` names
    an existing notebook inside ``server.root`` to open. With ``server`` (a
    :class:`LabServer`, e.g. the session fixture ``lab_server``) the notebook goes into a
    subfolder of its own and :meth:`close` shuts its kernel down and removes the folder;
    without it the session starts (and stops) its own server, with ``env`` added to the
    server's environment. The page is ``self.page`` (a :class:`Page`); ``self.port`` the
    server's port; ``self.marker`` the server's environment marker (see
    :class:`LabServer`).
    """

    def __init__(self, cells: list[str] | None = None, *, width: int = 1200,
                 height: int = 1000, timeout: float = 120.0, browser: Browser | None = None,
                 env: dict | None = None, server: LabServer | None = None,
                 notebook: str | Path | None = None):
        import nbformat

        if server is not None and env:
            raise ValueError("env is the server's: start a LabServer(env=...) for it")
        self._own_server = server is None
        self.server = LabServer(env=env, timeout=timeout) if server is None else server
        self.timeout = timeout
        self.port, self.token, self.marker = self.server.port, self.server.token, \
            self.server.marker
        self.base = self.server.base
        self.page = None
        self.folder = None
        try:
            if notebook is None:
                self.folder = Path(tempfile.mkdtemp(prefix="s-", dir=self.server.root))
                nb = nbformat.v4.new_notebook()
                nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                             "language": "python"}
                nb.cells = [nbformat.v4.new_code_cell(c) for c in cells or []]
                nbformat.write(nb, self.folder / "live.ipynb")
                notebook = self.folder / "live.ipynb"
            self.path = Path(notebook).resolve().relative_to(self.server.root).as_posix()
            self.browser = self.server.browser() if browser is None else browser
            self.open(width, height)
        except Exception:
            self.close()
            raise

    def open(self, width: int = 1200, height: int = 1000):
        """(Re)open the notebook in a new page and wait for its idle kernel."""
        self.page = self.browser.page(width, height)
        self.page.goto(self.server.url(self.path))
        self.page.wait_for(_NOTEBOOK_READY, timeout=self.timeout)

    def close_page(self):
        """Close the page (the kernel keeps running, as when a tab is closed)."""
        if self.page is not None:
            with contextlib.suppress(Exception):
                self.page.close()
            self.page = None

    def command(self, name: str):
        """Run a JupyterLab command (e.g. ``notebook:run-all-cells``)."""
        self.page.eval(f"jupyterapp.commands.execute({json.dumps(name)})")

    def run_next_cell(self):
        """Run the active cell and select the next one (Shift+Enter)."""
        self.command("notebook:run-cell-and-select-next")

    def run_all(self):
        self.command("notebook:run-all-cells")

    def save(self, timeout: float = 30.0):
        """Save the notebook (Ctrl+S) and wait until the panel is clean."""
        self.page.page.evaluate("jupyterapp.commands.execute('docmanager:save')")
        self.page.wait_for("(()=>{const w=jupyterapp.shell.currentWidget;"
                           "return w && w.context && !w.context.model.dirty})()",
                           timeout=timeout)

    def wait_idle(self, timeout: float = 120.0):
        self.page.wait_for(
            "(()=>{const w=jupyterapp.shell.currentWidget;"
            "return w.sessionContext.session.kernel.status === 'idle'})()", timeout=timeout)

    def run_first_render(self, timeout: float = 90.0):
        """Run the active cell (the one that shows the arm) and wait for its first frame."""
        self.run_next_cell()
        self.page.wait_for("(()=>{const x=document.querySelector('.lynxlab-meshcat-live');"
                           "return x && x.getAttribute('data-lynxlab-rendered-at')})()",
                           timeout=timeout)
        self.wait_idle()

    def kernel_id(self) -> str:
        return self.page.eval("jupyterapp.shell.currentWidget.sessionContext.session.kernel.id")

    def kernel_pid(self) -> int | None:
        """The kernel's process id (the server's child whose command line names the id)."""
        kid = self.kernel_id()
        for proc in Path("/proc").iterdir():
            if not proc.name.isdigit():
                continue
            try:
                cmd = (proc / "cmdline").read_bytes().decode("utf-8", "replace")
            except OSError:
                continue
            if kid in cmd and "ipykernel" in cmd:
                return int(proc.name)
        return None

    def close(self):
        self.close_page()
        if self._own_server:
            self.server.close()
            return
        if getattr(self, "path", None):
            with contextlib.suppress(Exception):
                self.server.shutdown_kernels(self.path)
        if self.folder is not None:
            shutil.rmtree(self.folder, ignore_errors=True)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def listening_ports(pid: int) -> list[int]:
    """TCP ports in LISTEN state owned by process ``pid`` (Linux /proc)."""
    inodes = set()
    fd_dir = Path(f"/proc/{pid}/fd")
    with contextlib.suppress(OSError):
        for fd in fd_dir.iterdir():
            with contextlib.suppress(OSError):
                target = os.readlink(fd)
                if target.startswith("socket:["):
                    inodes.add(target[8:-1])
    ports = []
    for table in ("tcp", "tcp6"):
        with contextlib.suppress(OSError):
            for line in Path(f"/proc/{pid}/net/{table}").read_text().splitlines()[1:]:
                parts = line.split()
                if parts[3] == "0A" and parts[9] in inodes:  # 0A = LISTEN
                    ports.append(int(parts[1].rsplit(":", 1)[1], 16))
    return sorted(ports)
