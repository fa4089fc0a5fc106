"""3D viewer: page weight of the static embeds and live set_pose -> picture delay.

    .venv/bin/python benchmarks/bench_3d.py          # needs /usr/bin/chromium

Prints the size of a pose embed and of an animation embed (bytes of page HTML; the
viewer asset is shared by the whole book), then, in headless Chromium on loopback:
the delay from a Python-side ``set_pose`` to the browser having drawn the new frame
through the widget comm (JupyterLab, what every kernel uses) and through the loopback
meshcat server (plain scripts). Numbers only; nothing is asserted. The browser harness
is the test suite's (``tests/browser.py``).
"""

from __future__ import annotations

import statistics
import sys
import time
from pathlib import Path

import numpy as np

from lynxlab.viz.arm3d import Arm3D
from lynxlab.viz.static_embed import viewer_js

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

N = 8
POSES = [np.radians([120.0 * np.sin(k), 66.0, 100.0 * np.cos(k), 45.0, 15.0 * k])
         for k in range(1, N + 1)]


def sizes() -> None:
    pose = Arm3D(mode="static", frames=True).show(np.radians([120, 66, 100, 45, 15]))
    t = np.linspace(0.0, 3.0, 3001)
    q = np.radians([120, 66, 100, 45, 15]) * (1 - np.exp(-t[:, None] / 0.3))
    movie = Arm3D(mode="static")
    anim = movie.animate(t, q)
    pb = movie.playback
    print(f"static pose embed:       {pose.nbytes / 1024:6.1f} KiB of page")
    print(f"static animation embed:  {anim.nbytes / 1024:6.1f} KiB of page "
          f"(t = 0-{pb.t1:.2f} s at speed {pb.speed:g}: {pb.play_seconds:.1f} s on screen)")
    print(f"shared viewer asset:     {len(viewer_js().encode()) / 1024:6.1f} KiB (once per book)")


def widget_latency() -> list[float]:
    from browser import LabSession

    cells = ["import numpy as np\nfrom lynxlab.viz.arm3d import Arm3D\n"
             "arm = Arm3D(mode='widget')\narm.show(np.zeros(5))"]
    cells += [f"arm.set_pose(np.array({list(map(float, q))}))" for q in POSES]
    out = []
    with LabSession(cells) as lab:
        b = lab.page
        lab.run_first_render()
        for k in range(1, N + 1):
            lab.run_next_cell()
            b.wait_for("document.querySelector('.lynxlab-meshcat-live')"
                       f".getAttribute('data-lynxlab-seq') === '{k}'", timeout=60)
            b.pump(0.15)
            sent, drawn = (float(b.eval("document.querySelector('.lynxlab-meshcat-live')"
                                        f".getAttribute('{a}')"))
                           for a in ("data-lynxlab-sent-at", "data-lynxlab-rendered-at"))
            out.append(drawn - sent)
            lab.wait_idle()
    return out


def server_latency() -> list[float]:
    from browser import Browser

    arm = Arm3D(mode="server")
    out = []
    try:
        arm.show(np.zeros(5))
        with Browser() as browser:
            b = browser.page(700, 500)
            b.goto(arm.url)
            b.wait_for("window.viewer && window.viewer.scene_tree.find(['meshcat','lynx6',"
                       "'frame_5']).object.position.x > 0.2")
            # the page timestamps every websocket message it has drawn
            b.eval("(()=>{const ws=window.viewer.connection; const h=ws.onmessage;"
                   "ws.onmessage=(m)=>{h(m); window.__n=(window.__n||0)+1; const n=window.__n;"
                   "requestAnimationFrame(()=>requestAnimationFrame(()=>{"
                   "window.__drawn=[n, Date.now()];}))};})()")
            n_msgs = arm.robot.n + 1  # one set_transform per frame
            for q in POSES:
                b.eval("window.__n = 0; window.__drawn = [0, 0]")
                t0 = time.time() * 1000.0
                arm.set_pose(q)
                drawn = b.wait_for(f"window.__drawn[0] >= {n_msgs} && window.__drawn[1]",
                                   interval=0.002)
                out.append(float(drawn) - t0)
                b.pump(0.1)
    finally:
        arm.close()
    return out


def _report(name, ms):
    print(f"{name}: median {statistics.median(ms):6.1f} ms, min {min(ms):6.1f}, "
          f"max {max(ms):6.1f} over {len(ms)} set_pose calls")


if __name__ == "__main__":
    sizes()
    _report("widget comm (JupyterLab)  set_pose -> frame drawn", widget_latency())
    _report("loopback meshcat server   set_pose -> frame drawn", server_latency())
