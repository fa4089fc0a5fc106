"""The 3D viewer in a real browser: headless Chromium (Debian's, driven by Playwright), no network.

- static (the book's embeds, served on 127.0.0.1 with the viewer asset): the arm is on
  the picture, no console error, the control panel is collapsed and its text is not
  exposed (page text, accessibility tree), the mouse wheel over a scene that was not
  clicked scrolls the page and leaves the camera alone (after a click it zooms), and an
  animation moves at the rate its caption states;
- live in JupyterLab (started by the test, automatic mode): the scene is the widget,
  renders and follows ``set_pose``, the kernel opens no listening socket for it and
  starts no meshcat server, and Run All twice leaves one live scene per cell;
- a plain script's loopback meshcat server (``mode="server"``) follows ``set_pose``.

Delays are printed, never asserted (speed belongs in benchmarks/). Screenshots go to
``_build/screenshots/3d/`` for a person to look at.
"""

from __future__ import annotations

import re
import time

import numpy as np
import pytest
from browser import (
    Browser,
    LabSession,
    arm_pixels,
    changed_pixels,
    listening_ports,
    non_blank,
    png_pixels,
    require_chromium,
    static_site,
)
from conftest import SCREENSHOTS

require_chromium()
pytestmark = pytest.mark.browser

DESIRED = np.radians([120.0, 66.0, 100.0, 45.0, 15.0])
SHOTS = SCREENSHOTS / "3d"
BOXES = ".lynxlab-meshcat"


def _wait_rendered(page, n, selector=BOXES):
    page.wait_for(f"(()=>{{const b=document.querySelectorAll('{selector}');"
                  f"return b.length === {n} && Array.from(b).every("
                  "x => x.getAttribute('data-lynxlab-rendered-at'))})()", timeout=60)


def _clip(page, index, selector=BOXES) -> dict:
    """The viewport rectangle of a scene (for a screenshot clip)."""
    return page.eval(f"(()=>{{const r=document.querySelectorAll('{selector}')[{index}]"
                     ".getBoundingClientRect();return {x:r.left,y:r.top,width:r.width,"
                     "height:r.height}})()")


def _shot(page, index, selector=BOXES, path=None) -> np.ndarray:
    """A screenshot of one scene (scrolled into view), as an (H, W, 3) array."""
    png = page.page.locator(selector).nth(index).screenshot()
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(png)
    return png_pixels(png)


def _camera(page, index):
    return page.eval(f"Array.from(document.querySelectorAll('{BOXES}')[{index}]"
                     ".lynxlabViewer.camera.position.toArray())")


@pytest.fixture(scope="module")
def static_page():
    from lynxlab.viz.arm3d import Arm3D

    pose = Arm3D(mode="static", frames=True).show(DESIRED)
    t = np.linspace(0.0, 2.0, 2001)
    q = DESIRED * (1 - np.exp(-t[:, None] / 0.1))
    movie = Arm3D(mode="static")
    anim = movie.animate(t, q)
    empty = Arm3D(mode="static")
    empty.state.set_property("/meshcat/lynx6", "visible", False)
    blank = empty.show()
    spacer = "<div style='height:1800px'>(the rest of the page)</div>"
    with static_site([pose._repr_html_(), anim._repr_html_(), blank._repr_html_(),
                      spacer]) as url:
        yield url, movie.playback


@pytest.fixture
def page():
    with Browser() as b:
        p = b.page(800, 900)
        yield p
        p.close()


def test_static_page_shows_the_arm_with_the_panel_collapsed_and_no_errors(static_page, page):
    url, _ = static_page
    page.goto(url)
    _wait_rendered(page, 3)
    page.pump(0.5)
    assert page.eval("typeof window.MeshCat.Viewer") == "function"
    shots = [_shot(page, i, path=SHOTS / f"static_{i}.png") for i in range(3)]
    pose, blank = shots[0], shots[2]
    n_arm, n_blank = arm_pixels(pose), arm_pixels(blank)
    stats = non_blank(pose)
    print(f"\nstatic pose: {n_arm} arm pixels (blank scene {n_blank}), {stats}")
    assert n_arm > 300, n_arm  # the links are on the picture
    assert n_blank < 20, n_blank  # the same scene with the arm hidden has none
    assert stats["ink"] > 0.9 and stats["colours"] > 50  # a rendered scene, not a blank box
    ys, xs = np.nonzero(pose[..., 0].astype(int) > pose[..., 2].astype(int) + 70)
    h, w = pose.shape[:2]  # the arm is around the middle of the viewer, not at its edges
    assert 0.2 * w < np.median(xs) < 0.8 * w and 0.15 * h < np.median(ys) < 0.85 * h
    # the panel is collapsed for the poses AND the animation: just its "Open Controls" bar
    panels = page.eval("Array.from(document.querySelectorAll('.lynxlab-meshcat .dg.main'))"
                       ".map(d => { const ul = d.querySelector(':scope > ul');"
                       "return {h: d.getBoundingClientRect().height, closed: ul.classList"
                       ".contains('closed'), inert: ul.hasAttribute('inert'), hidden: "
                       "ul.getAttribute('aria-hidden'), shown: getComputedStyle(ul).display}})")
    assert len(panels) == 3
    for p in panels:
        assert p["closed"] and p["inert"] and p["hidden"] == "true" and p["shown"] == "none", p
        assert p["h"] < 40, p  # not a third of the scene
    # its ~300 lines of scene-tree text are not what a reader, a search or a screen reader gets
    text = page.eval("document.body.innerText")
    tree = page.page.locator("body").aria_snapshot()
    for word in ("PointLightNegativeX", "SpotLight", "castShadow", "frame_3", "timeScale"):
        assert word not in text and word not in tree, word
    assert "Played at 1/" in text  # the caption is
    assert page.errors == [] and page.failed == [] and page.blocked == []


def test_opening_the_panel_exposes_it_again(static_page, page):
    url, _ = static_page
    page.goto(url)
    _wait_rendered(page, 3)
    page.page.locator(".lynxlab-meshcat .dg.main > .close-button").nth(1).click()
    page.pump(0.3)
    state = page.eval("(()=>{const ul=document.querySelectorAll('.lynxlab-meshcat .dg.main')[1]"
                      ".querySelector(':scope > ul'); return [ul.hasAttribute('inert'),"
                      "getComputedStyle(ul).display, ul.innerText]})()")
    assert state[0] is False and state[1] != "none" and "timeScale" in state[2]
    _shot(page, 1, path=SHOTS / "static_panel_opened.png")


def _settle(page, done, timeout: float = 10.0) -> None:
    """Let the page run until ``done()`` holds, at most ``timeout`` s (the assertion after
    it then says what did not happen)."""
    deadline = time.monotonic() + timeout
    while not done() and time.monotonic() < deadline:
        page.pump(0.1)


def test_wheel_scrolls_the_page_until_the_scene_is_clicked(static_page, page):
    url, _ = static_page
    page.goto(url)
    _wait_rendered(page, 3)
    page.pump(0.3)
    box = _clip(page, 0)
    cx, cy = box["x"] + box["width"] * 0.4, box["y"] + box["height"] * 0.6
    page.page.mouse.move(cx, cy)
    y0, cam0 = page.eval("window.scrollY"), _camera(page, 0)
    page.page.mouse.wheel(0, 240)
    # the page scrolls smoothly: on a busy machine that takes longer than a fixed pause
    # (CI at load ~6 on a slow host: still at 0 after 0.4 s), so each step waits for its
    # effect (at most 10 s: a wheel that does nothing still fails)
    _settle(page, lambda: page.eval("window.scrollY") > y0 + 100)
    y1, cam1 = page.eval("window.scrollY"), _camera(page, 0)
    hint = page.eval("document.querySelectorAll('.lynxlab-meshcat-hint')[0].className")
    page.screenshot(path=SHOTS / "static_wheel_hint.png")
    print(f"\nwheel over an unclicked scene: scrollY {y0} -> {y1}, camera {cam0} -> {cam1}")
    assert y1 > y0 + 100  # the page scrolled
    assert np.allclose(cam0, cam1)  # the viewer did not zoom
    assert "lynxlab-show" in hint  # and said how to zoom
    # clicked: the wheel zooms the scene and the page stays
    page.eval("window.scrollTo(0, 0)")
    page.pump(0.2)
    page.page.mouse.click(cx, cy)
    y2, cam2 = page.eval("window.scrollY"), _camera(page, 0)
    page.page.mouse.wheel(0, 240)
    _settle(page, lambda: not np.allclose(_camera(page, 0), cam2))  # the camera moved
    page.pump(0.2)  # and a page that would scroll has had the time to start
    y3, cam3 = page.eval("window.scrollY"), _camera(page, 0)
    assert y3 == y2 and not np.allclose(cam2, cam3), (y2, y3, cam2, cam3)
    # the pointer leaves the scene: the wheel belongs to the page again (Escape too)
    page.page.mouse.move(cx, box["y"] + box["height"] + 400)
    page.page.mouse.move(cx, cy)
    page.page.mouse.wheel(0, 240)
    _settle(page, lambda: page.eval("window.scrollY") > y3 + 100)
    assert page.eval("window.scrollY") > y3 + 100 and np.allclose(_camera(page, 0), cam3)
    page.eval("window.scrollTo(0, 0)")
    page.pump(0.2)
    page.page.mouse.click(cx, cy)
    engaged = page.eval(f"document.querySelector('{BOXES}').lynxlabEngaged")
    page.page.keyboard.press("Escape")
    engaged = [engaged, page.eval(f"document.querySelector('{BOXES}').lynxlabEngaged")]
    cam4 = _camera(page, 0)
    page.page.mouse.wheel(0, 240)
    # the page scrolls smoothly: on a busy machine that takes longer than a fixed pause
    _settle(page, lambda: page.eval("window.scrollY") > 100, timeout=3.0)
    y5 = page.eval("window.scrollY")
    assert engaged == [True, False] and y5 > 100, (engaged, y5)  # Escape released it
    assert np.allclose(_camera(page, 0), cam4)
    assert page.errors == []


def test_static_animation_moves_at_the_rate_its_caption_states(static_page, page):
    url, plan = static_page
    page.goto(url)
    _wait_rendered(page, 3)
    sel = f"document.querySelectorAll('{BOXES}')[1].lynxlabViewer.animator"
    assert page.eval(f"{sel}.playing") is True
    # the clip the browser plays lasts what the caption says: shown / speed, plus the hold
    duration = page.eval(f"{sel}.duration")
    assert duration == pytest.approx(plan.play_seconds + plan.hold, rel=0.01)
    caption = page.eval(f"document.querySelectorAll('{BOXES}')[1].parentElement"
                        ".querySelector('.lynxlab-meshcat-caption').innerText")
    assert f"Played at 1/{round(1 / plan.speed)} speed" in caption
    assert f"takes {plan.play_seconds:.1f} s on screen" in caption
    page.page.locator(BOXES).nth(1).scroll_into_view_if_needed()
    page.eval(f"{sel}.reset()")  # from the start of the loop (it keeps playing)
    a = _shot(page, 1, path=SHOTS / "static_anim_a.png")
    page.pump(1.0)
    b = _shot(page, 1, path=SHOTS / "static_anim_b.png")
    n = changed_pixels(a, b)
    print(f"\nanimation: {duration:.2f} s loop at speed {plan.speed:g}; "
          f"{n} pixels changed in 1 s of playback")
    assert n > 200
    assert page.errors == []


# -- live: JupyterLab, automatic mode ----------------------------------------------------
LIVE_CELLS = [
    "import numpy as np\nfrom lynxlab.viz.arm3d import Arm3D",
    "arm = Arm3D()\narm.show(np.zeros(5))",
    "arm.set_pose(np.radians([120.0, 66.0, 100.0, 45.0, 15.0]))",
    "t = np.linspace(0.0, 2.0, 201)\n"
    "Arm3D(height=300).animate(t, np.outer(1 - np.exp(-t / 0.2), [2.0, 1.1, 1.7, 0.8, 0.3]))",
    "from lynxlab.viz.meshcat_widget import live_widgets\n"
    "print('live scenes:', len(live_widgets()), arm.mode)",
]
LIVE = ".lynxlab-meshcat-live"


def _prompt(page, index) -> str:
    return page.eval(f"document.querySelectorAll('.jp-Notebook .jp-Cell')[{index}]"
                     ".querySelector('.jp-InputPrompt').innerText.trim()")


def _wait_cell(page, index, after: str = "", want: str = "", timeout: float = 120.0) -> str:
    """Wait until cell ``index`` has run (a new prompt number, ``want`` in its output)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        p = _prompt(page, index)
        if re.fullmatch(r"\[\d+\]:", p) and p != after:
            out = page.eval(f"document.querySelectorAll('.jp-Notebook .jp-Cell')[{index}]"
                            ".querySelector('.jp-OutputArea').innerText")
            if want in out:
                return out
        page.pump(0.1)
    raise TimeoutError(f"cell {index} did not run (prompt {_prompt(page, index)!r})")


def test_live_jupyterlab_widget_follows_set_pose_opens_no_port_and_reruns_replace(lab_server):
    pytest.importorskip("jupyterlab")
    from lynxlab.viz.meshcat_server import find_server_processes

    SHOTS.mkdir(parents=True, exist_ok=True)
    with LabSession(LIVE_CELLS, server=lab_server) as lab:
        pg = lab.page
        lab.run_next_cell()
        _wait_cell(pg, 0)
        kpid = lab.kernel_pid()
        assert kpid is not None
        ports_before = listening_ports(kpid)
        t0 = time.perf_counter()
        lab.run_first_render()
        print(f"\nfirst frame of the widget {1000 * (time.perf_counter() - t0):.0f} ms after "
              "running the cell")
        pg.pump(0.5)
        before = _shot(pg, 0, LIVE, path=SHOTS / "lab_home.png")
        assert arm_pixels(before) > 500, arm_pixels(before)
        lab.run_next_cell()
        pg.wait_for(f"document.querySelector('{LIVE}').getAttribute('data-lynxlab-seq') === '1'",
                    timeout=60)
        sent, drawn = (float(pg.eval(f"document.querySelector('{LIVE}').getAttribute('{a}')"))
                       for a in ("data-lynxlab-sent-at", "data-lynxlab-rendered-at"))
        pg.pump(0.3)
        after = _shot(pg, 0, LIVE, path=SHOTS / "lab_set_pose.png")
        n = changed_pixels(before, after)
        print(f"widget comm: set_pose -> frame drawn {drawn - sent:.0f} ms; {n} pixels changed")
        assert n > 500
        lab.run_next_cell()  # the animation
        _wait_cell(pg, 3)
        lab.run_next_cell()  # count the live scenes
        out = _wait_cell(pg, 4, want="live scenes")
        assert "live scenes: 2 widget" in out, out
        # no port and no server: only the kernel's own ZMQ sockets listen
        ports_after = listening_ports(kpid)
        print(f"kernel {kpid} listening ports before the 3D cells {ports_before}, "
              f"after {ports_after}")
        assert ports_after == ports_before
        assert find_server_processes(lab.marker) == []
        # Run All, twice: still one live scene per 3D cell (the old widgets are closed)
        for k in (1, 2):
            last = _prompt(pg, 4)
            lab.run_all()
            out = _wait_cell(pg, 4, after=last, want="live scenes")
            _wait_rendered(pg, 2, LIVE)
            print(f"after Run All #{k}: {out.strip()}")
            assert "live scenes: 2 widget" in out, out
        pg.pump(0.5)
        pg.screenshot(path=SHOTS / "lab_after_run_all.png")
        assert pg.eval(f"document.querySelectorAll('{LIVE}').length") == 2
        assert listening_ports(kpid) == ports_before
        assert find_server_processes(lab.marker) == []
        hosts = pg.eval("Array.from(new Set(performance.getEntriesByType('resource')"
                        ".map(e => new URL(e.name).host)))")
        assert set(hosts) <= {f"127.0.0.1:{lab.port}"}, hosts
        assert pg.blocked == []
        errors = [e for e in pg.errors if "meshcat" in e.lower() or "lynxlab" in e.lower()]
        assert errors == []


# -- a plain script: the loopback server ----------------------------------------------------
def test_script_loopback_server_follows_set_pose(page):
    from lynxlab.viz.arm3d import Arm3D

    arm = Arm3D(mode="server")
    try:
        arm.show(np.zeros(5))
        assert arm.url.startswith("http://127.0.0.1:")
        page.goto(arm.url)
        page.wait_for("window.viewer && window.viewer.scene_tree.find(['meshcat','lynx6',"
                      "'frame_5','gripper','palm','<object>']).object.type === 'Mesh'")
        page.pump(0.5)
        before = png_pixels(page.screenshot())
        assert arm_pixels(before) > 500
        x5 = float(arm.robot.fk(DESIRED)[0, 3])
        t0 = time.perf_counter()
        arm.set_pose(DESIRED)
        page.wait_for("Math.abs(window.viewer.scene_tree.find(['meshcat','lynx6','frame_5'])"
                      f".object.position.x - ({x5})) < 1e-3", interval=0.005)
        dt = time.perf_counter() - t0
        page.pump(0.3)
        after = png_pixels(page.screenshot(path=SHOTS / "server_set_pose.png"))
        assert changed_pixels(before, after) > 500
        print(f"\nloopback server: set_pose -> scene updated {1000 * dt:.0f} ms")
    finally:
        arm.close()
