"""The three live tuners in JupyterLab, in headless Chromium (the lead's ``tests/browser.py``).

One notebook holds the three tuners, one cell each, exactly as the book's pages call them
(``XTuner().show()``). After Run All every tuner shows its sliders and its picture; a new
value typed into a slider's readout (as a reader would, then Enter) makes the kernel
redraw, and the picture's pixels change. The time from the Enter key to the new picture
being decoded in the page is printed twice per tuner: after a typed jump (the axes change,
the background is redrawn) and after a small move, the update a drag sends. Nothing here
asserts a time (a busy machine must not fail a correct course): the latency goals are
measured by ``python3 tasks.py bench`` (benchmarks/bench_tuners.py), on a quiet machine.
Then one slider of each tuner is dragged with the
mouse: the picture follows while dragging (screenshots mid-drag), the kernel runs at most
one update per value it receives (ipywidgets merges the moves made while an update runs:
the report prints moves, values and updates), and after the drag the tuner holds the
slider's last value.
"""

from __future__ import annotations

import pytest
from browser import LabSession, changed_pixels, png_pixels, require_chromium
from conftest import SCREENSHOTS

require_chromium()
pytest.importorskip("jupyterlab")
pytestmark = pytest.mark.browser

SHOTS = SCREENSHOTS / "live"
# (module, class, slider to change, the new value typed into its readout)
TUNERS = [
    ("pid_tuner", "PIDTuner", 0, "30"),
    ("flc_tuner", "FLCTuner", 2, "0.6"),
    ("fsc_tuner", "FSCTuner", 0, "0"),
]
PANEL = "document.querySelectorAll('.lynxlab-tuner')"

# a picture is "new" when the img has another src and it has been decoded
WATCH_JS = """(i) => {
  const img = document.querySelectorAll('.lynxlab-tuner')[i].querySelector('img');
  window.__tuner = {src: img.src, t1: null};
  const obs = new MutationObserver(() => {
    if (img.src !== window.__tuner.src && window.__tuner.t1 === null) {
      img.decode().then(() => { window.__tuner.t1 = performance.now(); }, () => {});
    }
  });
  obs.observe(img, {attributes: true, attributeFilter: ['src']});
  return img.src;
}"""


# a small move after the typed value: what a drag sends (the axes stay, only curves change)
NUDGE = {"PIDTuner": "30.5", "FLCTuner": "0.62", "FSCTuner": "0.05"}
MOVES = 24  # mouse moves of a drag, each a new slider value


def _cells():
    return [f"from lynxlab.viz.{mod} import {cls}\ntu{i} = {cls}()\ntu{i}.show()"
            for i, (mod, cls, *_) in enumerate(TUNERS)]


def _kernel(lab, code: str) -> str:
    """Run ``code`` in the notebook's kernel (not in a cell); its printed output."""
    return lab.page.page.evaluate("""async (code) => {
      const k = jupyterapp.shell.currentWidget.sessionContext.session.kernel;
      let out = '';
      const f = k.requestExecute({code: code, silent: false, store_history: false});
      f.onIOPub = (m) => { if (m.header.msg_type === 'stream') out += m.content.text; };
      await f.done;
      return out;
    }""", code)


def _drag(lab, i, slider, name, dx=50):
    """Drag slider ``slider`` of panel ``i`` right by ``dx`` px in two fast bursts of mouse
    moves (as a hand does), a screenshot after each; ``(shots, events, updates)``."""
    page = lab.page.page
    handle = page.locator(".lynxlab-tuner").nth(i).locator(".noUi-handle").nth(slider)
    handle.scroll_into_view_if_needed()
    box = handle.bounding_box()
    x, y = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    counts = f"print(tu{i}.n_events, tu{i}.n_updates)"
    e0, n0 = map(int, _kernel(lab, counts).split())
    shots = [_shot(lab, i, f"{name}_drag0.png")]
    page.mouse.move(x, y)
    page.mouse.down()
    for k in (1, 2):
        page.mouse.move(x + k * dx / 2, y, steps=MOVES // 2)
        page.wait_for_timeout(100)
        shots.append(_shot(lab, i, f"{name}_drag{k}.png"))
    page.mouse.up()
    lab.page.pump(1.0)
    lab.wait_idle()
    e1, n1 = map(int, _kernel(lab, counts).split())
    return shots, e1 - e0, n1 - n0


def _shot(lab, i, name):
    loc = lab.page.page.locator(".lynxlab-tuner").nth(i)
    loc.scroll_into_view_if_needed()
    lab.page.pump(0.2)
    data = loc.screenshot()
    SHOTS.mkdir(parents=True, exist_ok=True)
    (SHOTS / name).write_bytes(data)
    img = lab.page.page.locator(".lynxlab-tuner").nth(i).locator("img")
    return png_pixels(img.screenshot())


def _change(lab, i, slider, value) -> float:
    """Type ``value`` into slider ``slider`` of panel ``i``; ms until the new picture."""
    page = lab.page
    page.page.evaluate(WATCH_JS, i)
    readout = page.page.locator(".lynxlab-tuner").nth(i).locator(".widget-readout").nth(slider)
    readout.click()
    page.page.keyboard.press("Control+A")
    page.page.keyboard.type(value)
    t0 = page.eval("performance.now()")
    page.page.keyboard.press("Enter")
    t1 = page.wait_for("window.__tuner.t1", timeout=60)
    return float(t1) - float(t0)


def test_three_tuners_render_and_follow_their_sliders(lab_server):
    with LabSession(_cells(), width=1300, height=1100, timeout=180, server=lab_server) as lab:
        lab.run_all()
        lab.wait_idle(timeout=180)
        page = lab.page
        page.wait_for(f"{PANEL}.length === 3 && Array.from({PANEL}).every(p => "
                      "p.querySelector('img') && p.querySelector('img').naturalWidth > 100)",
                      timeout=120)
        n_sliders = page.eval(f"Array.from({PANEL}).map(p => "
                              "p.querySelectorAll('.widget-slider').length)")
        assert n_sliders == [5, 4, 8], n_sliders
        # no "<Figure size ...>" text anywhere in the outputs
        text = page.eval("document.querySelector('.jp-Notebook').innerText")
        assert "<Figure size" not in text
        report = []
        for i, (_mod, cls, slider, value) in enumerate(TUNERS):
            before = _shot(lab, i, f"{cls}_before.png")
            ms = _change(lab, i, slider, value)
            lab.wait_idle()
            after = _shot(lab, i, f"{cls}_after.png")
            changed = changed_pixels(before, after)
            assert changed > 200, (cls, changed)
            ms2 = _change(lab, i, slider, NUDGE[cls])  # one slider step further
            lab.wait_idle()
            kernel_ms = 1e3 * float(_kernel(lab, f"print(tu{i}.update_seconds)"))
            # printed for the record, not asserted (tasks.py bench holds the goals)
            report.append(f"{cls}: typed jump -> new picture {ms:.0f} ms (the axes change: "
                          f"full redraw); one step further {ms2:.0f} ms (kernel update "
                          f"{kernel_ms:.0f} ms; {changed} pixels changed)")
            shots, events, updates = _drag(lab, i, slider, cls)
            _shot(lab, i, f"{cls}_after_drag.png")
            # the picture moved during each half of the drag
            assert changed_pixels(shots[0], shots[1]) > 100, cls
            assert changed_pixels(shots[1], shots[2]) > 100, cls
            readout = page.page.locator(".lynxlab-tuner").nth(i).locator(
                ".widget-readout").nth(slider).inner_text()
            field = ("Kp", "k_u", "kp_spread")[i]
            held = float(_kernel(lab, f"print(tu{i}.settings.{field})"))
            assert float(readout) == pytest.approx(held, rel=1e-2, abs=1e-3), \
                (cls, readout, held)
            # no queue: one update per value the kernel received (the widget front end
            # merges the moves made while an update runs; see Tuner._on_change)
            assert 1 <= updates <= events <= MOVES, (cls, events, updates)
            report.append(f"{cls}: a drag of {MOVES} fast mouse moves sent {events} slider "
                          f"values to the kernel, which ran {updates} updates")
        bad = [e for e in page.errors if "favicon" not in e]
        print("\n" + "\n".join(report))
        assert not bad, bad
