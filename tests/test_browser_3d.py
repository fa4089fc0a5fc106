"""The 3D viewer in a real browser: headless Chromium (Debian's, no network).

- static: a page built from :func:`lynxlab.viz.static_embed.embed_html` plus the viewer
  asset, served on 127.0.0.1, shows the arm, logs no console error, and an animation
  moves between two screenshots;
- live, no port (widget comm): a notebook in JupyterLab on loopback shows the arm, and
  the picture changes after a Python-side ``set_pose`` (the delay is printed, never
  asserted: speed belongs in benchmarks/);
- live, loopback meshcat server: the same through the server's own page.

Chromium comes from ``.ci/install_browser.sh``; without it these tests skip on a
developer's machine, but fail in CI (``CI`` set), where the install must have worked.
"""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from lynxlab.viz._cdp import chromium_path

if os.environ.get("CI") and chromium_path() is None:
    raise RuntimeError("CI: headless Chromium is missing (.ci/install_browser.sh failed)")
pytestmark = [
    pytest.mark.browser,
    pytest.mark.skipif(chromium_path() is None, reason="chromium missing: .ci/install_browser.sh"),
]
pytest.importorskip("websocket")

DESIRED = np.radians([120.0, 66.0, 100.0, 45.0, 15.0])


def _wait_rendered(browser, n):
    browser.wait_for(f"(()=>{{const b=document.querySelectorAll('.lynxlab-meshcat');"
                     f"return b.length === {n} && Array.from(b).every("
                     "x => x.getAttribute('data-lynxlab-rendered-at'))})()", timeout=60)


@pytest.fixture(scope="module")
def static_page():
    from lynxlab.viz._livecheck import static_site
    from lynxlab.viz.arm3d import Arm3D

    pose = Arm3D(mode="static", frames=True).show(DESIRED)
    t = np.linspace(0.0, 2.0, 2001)
    q = DESIRED * (1 - np.exp(-t[:, None] / 0.3))
    anim = Arm3D(mode="static").animate(t, q, speed=0.5)
    empty = Arm3D(mode="static")
    empty.state.set_property("/meshcat/lynx6", "visible", False)
    blank = empty.show()
    with static_site([pose._repr_html_(), anim._repr_html_(), blank._repr_html_()]) as url:
        yield url


def test_static_page_shows_the_arm_without_console_errors(static_page):
    from lynxlab.viz._cdp import Chromium
    from lynxlab.viz._livecheck import arm_pixels, box_clip, png_pixels

    with Chromium(800, 1500) as browser:
        browser.goto(static_page)
        _wait_rendered(browser, 3)
        browser.pump(0.5)
        assert browser.eval("typeof window.MeshCat.Viewer") == "function"
        shot = png_pixels(browser.screenshot())
        boxes = [box_clip(browser, i) for i in range(3)]

        def crop(b):
            return shot[int(b["y"]):int(b["y"] + b["height"]), int(b["x"]):int(b["x"] + b["width"])]

        pose, blank = crop(boxes[0]), crop(boxes[2])
        n_arm, n_blank = arm_pixels(pose), arm_pixels(blank)
        assert n_arm > 300, n_arm  # the links are on the picture
        assert n_blank < 20, n_blank  # the same scene with the arm hidden has none
        # where the arm is: around the middle of the viewer, not at its edges
        ys, xs = np.nonzero(pose[..., 0].astype(int) > pose[..., 2].astype(int) + 70)
        h, w = pose.shape[:2]
        assert 0.2 * w < np.median(xs) < 0.8 * w and 0.15 * h < np.median(ys) < 0.85 * h
        assert np.abs(pose.astype(int) - blank.astype(int)).sum(axis=2).max() > 100
        assert browser.console_errors() == []


def test_static_animation_moves(static_page):
    from lynxlab.viz._cdp import Chromium
    from lynxlab.viz._livecheck import box_clip, png_pixels

    with Chromium(800, 1500) as browser:
        browser.goto(static_page)
        _wait_rendered(browser, 3)
        assert browser.eval("document.querySelectorAll('.lynxlab-meshcat')[1]"
                            ".lynxlabViewer.animator.playing") is True
        clip = box_clip(browser, 1)
        a = png_pixels(browser.screenshot(clip))
        browser.pump(0.8)
        b = png_pixels(browser.screenshot(clip))
        diff = np.abs(a.astype(int) - b.astype(int)).sum(axis=2)
        assert np.count_nonzero(diff > 60) > 200
        assert browser.console_errors() == []


def _changed_pixels(a, b) -> int:
    return int(np.count_nonzero(np.abs(a.astype(int) - b.astype(int)).sum(axis=2) > 60))


def test_live_widget_in_jupyterlab_follows_set_pose():
    pytest.importorskip("jupyterlab")
    from lynxlab.viz._livecheck import LabSession, arm_pixels, png_pixels
    from lynxlab.viz.meshcat_server import find_server_processes

    cells = [
        "import numpy as np\nfrom lynxlab.viz.arm3d import Arm3D\n"
        "arm = Arm3D(mode='widget')\narm.show(np.zeros(5))",
        "arm.set_pose(np.radians([120.0, 66.0, 100.0, 45.0, 15.0]))",
    ]
    with LabSession(cells) as lab:
        b = lab.browser
        lab.run_first_render()
        b.pump(0.5)
        clip = b.eval("(()=>{const r=document.querySelector('.lynxlab-meshcat-live')"
                      ".getBoundingClientRect();return {x:r.left,y:r.top,width:r.width,"
                      "height:r.height}})()")
        before = png_pixels(b.screenshot(clip))
        assert arm_pixels(before) > 500
        lab.run_next_cell()
        b.wait_for("document.querySelector('.lynxlab-meshcat-live')"
                   ".getAttribute('data-lynxlab-seq') === '1'", timeout=60)
        sent = float(b.eval("document.querySelector('.lynxlab-meshcat-live')"
                            ".getAttribute('data-lynxlab-sent-at')"))
        drawn = float(b.eval("document.querySelector('.lynxlab-meshcat-live')"
                             ".getAttribute('data-lynxlab-rendered-at')"))
        b.pump(0.3)
        after = png_pixels(b.screenshot(clip))
        assert _changed_pixels(before, after) > 500
        print(f"\nwidget comm: set_pose -> frame drawn {drawn - sent:.0f} ms")
        # no port: the kernel started no meshcat server, the page talks only to JupyterLab
        assert find_server_processes(lab.marker) == []
        hosts = b.eval("Array.from(new Set(performance.getEntriesByType('resource')"
                       ".map(e => new URL(e.name).host)))")
        assert set(hosts) <= {f"127.0.0.1:{lab.port}"}, hosts
        errors = [e for e in b.console_errors() if "meshcat" in e.lower() or "lynxlab" in e]
        assert errors == []


def test_live_loopback_server_follows_set_pose():
    from lynxlab.viz._cdp import Chromium
    from lynxlab.viz._livecheck import arm_pixels, png_pixels
    from lynxlab.viz.arm3d import Arm3D

    arm = Arm3D(mode="server")
    try:
        arm.show(np.zeros(5))
        assert arm.url.startswith("http://127.0.0.1:")
        with Chromium(700, 500) as b:
            b.goto(arm.url)
            b.wait_for("window.viewer && window.viewer.scene_tree.find(['meshcat','lynx6',"
                       "'frame_5','gripper','palm','<object>']).object.type === 'Mesh'")
            b.pump(0.5)
            before = png_pixels(b.screenshot())
            assert arm_pixels(before) > 500
            x5 = float(arm.robot.fk(DESIRED)[0, 3])
            t0 = time.perf_counter()
            arm.set_pose(DESIRED)
            b.wait_for("Math.abs(window.viewer.scene_tree.find(['meshcat','lynx6','frame_5'])"
                       f".object.position.x - ({x5})) < 1e-3", interval=0.005)
            dt = time.perf_counter() - t0
            b.pump(0.3)
            after = png_pixels(b.screenshot())
            assert _changed_pixels(before, after) > 500
            print(f"\nloopback server: set_pose -> scene updated {1000 * dt:.0f} ms")
    finally:
        arm.close()
