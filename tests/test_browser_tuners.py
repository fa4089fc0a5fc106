"""The three live tuners in JupyterLab, in headless Chromium (the lead's ``tests/browser.py``).

One notebook holds the three tuners, one cell each, exactly as the book's pages call them
(``XTuner().show()``). After Run All every tuner shows its sliders and its picture; a new
value typed into a slider's readout (as a reader would, then Enter) makes the kernel
redraw, and the picture's pixels change. The time from the Enter key to the new picture
being decoded in the page is printed (speed goals belong to ``benchmarks/``; the 250 ms
browser goal is reported, not asserted, because this machine is shared).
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


def _cells():
    return [f"from lynxlab.viz.{mod} import {cls}\n{cls}().show()" for mod, cls, *_ in TUNERS]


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


def test_three_tuners_render_and_follow_their_sliders():
    with LabSession(_cells(), width=1300, height=1100, timeout=180) as lab:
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
            ms2 = _change(lab, i, slider, "0.2" if cls == "FSCTuner" else value.replace("0", "1", 1)
                          if cls == "FLCTuner" else "20")
            lab.wait_idle()
            report.append(f"{cls}: slider change -> new picture {ms:.0f} ms, then {ms2:.0f} ms "
                          f"({changed} pixels changed; goal <= 250 ms)")
        bad = [e for e in page.errors if "favicon" not in e]
        print("\n" + "\n".join(report))
        assert not bad, bad
