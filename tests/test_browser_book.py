"""The built book as a reader's browser shows it: headless Chromium, network blocked.

Every page of the built book (``built_book``, one build per session) is served on
127.0.0.1 and opened in Chromium through Playwright; any request to another host is
aborted and recorded. One pass over the pages collects what each shows, then the
tests below judge it:

- no console error, no failed request, no request that needed the network;
- every figure the executed notebook produced is an ``<img>`` on its page, loaded;
- maths is typeset offline: no ``\\(``, ``\\[`` or ``$$`` is left in the text a reader
  sees (code excluded), every maths element holds MathJax output, no TeX error;
- tables have padding between cells and no column without a header and values;
- the 3D pages and the three tuner pages look like something: screenshots written to
  ``_build/screenshots/`` for a person, with pixel statistics asserted here;
- every page reads well (issue 22): text in outputs, captions and tables has a WCAG
  contrast >= 4.5:1 against its effective background in light AND dark mode; every
  figure a cell draws is a numbered figure with a caption and an alt text that describes
  it (not its file path), shown at a scale where its text is >= 9 px on screen, and
  opens full size on a click; no display equation, code line or output is cut off
  silently (text outputs wrap; whatever scrolls says so); no output is a raw dataclass
  repr; a page's first view loads < 2 MB; the same at a phone's 390 px for a few pages.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest
from browser import Browser, non_blank, png_pixels, require_chromium, serve_dir
from conftest import ROOT, SCREENSHOTS

require_chromium()
pytestmark = [pytest.mark.book, pytest.mark.browser]

#: WCAG AA for body text
MIN_CONTRAST = 4.5
#: figure text on screen (its most common size, tick labels and titles), CSS px
MIN_FIGURE_TEXT_PX = 9.0
#: the same on a 390 px phone, for a figure of many panels (laid out for the column:
#: rows rather than a wide strip; a one-panel figure may need its full-size view there)
MIN_PHONE_FIGURE_TEXT_PX = 6.0
#: how many panels make a figure "many-panel" (its alt text counts them)
MANY_PANELS = 4
#: what a page's first view may load (HTML, scripts, styles, fonts, images, data)
MAX_FIRST_VIEW_BYTES = 2_000_000
#: pages also read at a phone's width (the issue's examples)
PHONE_PAGES = ("book/02_kinematics_and_modelling/01_dh_and_forward_kinematics.html",
               "book/03_pid_control/06_step_response_metrics.html",
               "book/06_results/02_flc_on_the_arm.html",
               "book/06_results/05_claims.html",
               "book/07_beyond_the_thesis/03_parameter_uncertainty.html",
               "book/03_pid_control/05_live_pid_tuner.html")
#: the alt text of a figure whose PNG carries no description (book/_ext/lynxlab_book.py)
UNDESCRIBED = "A figure drawn by the code cell above."
#: a dataclass's default repr: ``Name(field=...`` (or numpy's ``np.float64(``)
RAW_REPR = re.compile(r"\b(?:[A-Z][A-Za-z0-9]+\((?:[A-Za-z_][A-Za-z0-9_]*=)|np\.float64\()")

TUNER_PAGES = ("book/03_pid_control/05_live_pid_tuner",
               "book/04_fuzzy_logic_control/05_live_tuner",
               "book/05_fuzzy_supervisory_control/03_live_tuner")
SKIP_DIRS = ("_static", "_sources", "_images", "_downloads")

#: what a page shows, read in the browser after MathJax has finished
PAGE_JS = r"""
async () => {
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    // bounded: a MathJax that never finishes shows as untypeset maths, not a hang
    await Promise.race([MathJax.startup.promise, new Promise(r => setTimeout(r, 20000))]);
  }
  // what the first view loaded, before the figures further down are fetched (they load
  // lazily: the book marks them loading="lazy")
  const weight = pageWeight();
  const imgs = Array.from(document.querySelectorAll('.cell_output img'));
  imgs.forEach(i => { i.loading = 'eager'; });
  await Promise.all(imgs.map(i => i.complete ? null :
      new Promise(r => { i.onload = r; i.onerror = r; })));
  const main = document.querySelector('main') || document.body;
  const clone = main.cloneNode(true);
  clone.querySelectorAll('pre, code, script, style, mjx-container, mjx-assistive-mml, '
      + '.highlight, textarea').forEach(e => e.remove());
  const text = clone.textContent;
  const raw = [];
  for (const d of ['\\(', '\\[', '$$']) {
    let i = text.indexOf(d);
    if (i >= 0) raw.push(text.slice(Math.max(0, i - 40), i + 60).replace(/\s+/g, ' '));
  }
  const maths = Array.from(document.querySelectorAll('span.math, div.math'));
  const cells = Array.from(document.querySelectorAll('main table td'));
  const pad = cells.slice(0, 50).map(td => parseFloat(getComputedStyle(td).paddingLeft));
  const emptyCols = [];
  // data tables (Sphinx's index pages use empty layout columns: not data)
  document.querySelectorAll('main table:not(.indextable):not(.modindextable)').forEach((t, k) => {
    const rows = Array.from(t.rows).map(r => Array.from(r.cells).map(c => c.textContent.trim()));
    if (!rows.length) return;
    const width = Math.max(...rows.map(r => r.length));
    for (let j = 0; j < width; j++) {
      if (rows.every(r => !r[j])) emptyCols.push(`table ${k + 1}, column ${j + 1}`);
    }
  });
  return {
    images: imgs.length,
    broken: imgs.filter(i => !(i.naturalWidth > 0)).map(i => i.src.slice(0, 80)),
    raw: raw,
    maths: maths.length,
    untypeset: maths.filter(m => !m.querySelector('mjx-container')).length,
    merror: document.querySelectorAll('mjx-merror').length,
    padding: pad.length ? Math.min(...pad) : null,
    emptyCols: emptyCols,
    scenes: document.querySelectorAll('.lynxlab-meshcat').length,
    figureText: (main.textContent.match(/<Figure size [^>]*>/g) || []).length,
    figures: figuresShown(),
    tocCut: await tocCut(),
    overflow: await overflowing(),
    outputs: Array.from(document.querySelectorAll('.cell_output pre'))
        .map(p => p.textContent).filter(t => /[A-Z][A-Za-z0-9]+\(|np\.float64/.test(t))
        .map(t => t.slice(0, 2000)),
    contrast: contrastOf(),
    weight: weight,
  };
}
"""

#: helpers of PAGE_JS (evaluated before it on every page)
HELPERS_JS = r"""
(() => {
  const rgba = (c) => {
    const m = c.match(/rgba?\(([^)]+)\)/);
    if (!m) return [0, 0, 0, 0];
    const v = m[1].split(/[ ,\/]+/).filter(Boolean).map(Number);
    return [v[0], v[1], v[2], v.length > 3 ? v[3] : 1];
  };
  const over = (top, under) => {  // alpha compositing, under is opaque
    const a = top[3];
    return [0, 1, 2].map(i => top[i] * a + under[i] * (1 - a)).concat([1]);
  };
  const lum = (c) => {
    const f = (x) => { x /= 255; return x <= 0.03928 ? x / 12.92 : ((x + 0.055) / 1.055) ** 2.4; };
    return 0.2126 * f(c[0]) + 0.7152 * f(c[1]) + 0.0722 * f(c[2]);
  };
  const background = (el) => {  // the opaque colour behind el: its ancestors composited
    const layers = [];
    for (let e = el; e; e = e.parentElement) {
      const b = rgba(getComputedStyle(e).backgroundColor);
      if (b[3] > 0) layers.push(b);
      if (b[3] >= 1) break;
    }
    let out = [255, 255, 255, 1];
    for (let i = layers.length - 1; i >= 0; i--) out = over(layers[i], out);
    return out;
  };
  window.lynxlabContrast = (el) => {
    const bg = background(el);
    const fg = over(rgba(getComputedStyle(el).color), bg);
    const [a, b] = [lum(fg), lum(bg)].sort((x, y) => y - x);
    return (a + 0.05) / (b + 0.05);
  };
  // text in outputs, figure and table captions, tables, tuner notes
  const TEXT = '.cell_output *, figcaption, figcaption *, caption, caption *, main table th, '
    + 'main table td, main table th *, main table td *';
  window.contrastOf = () => {
    const worst = [];
    let n = 0, min = Infinity;
    for (const el of document.querySelectorAll(TEXT)) {
      if (n > 4000) break;
      if (el.closest('mjx-container, .lynxlab-meshcat, script, style')) continue;
      const own = Array.from(el.childNodes).some(c => c.nodeType === 3 && c.textContent.trim());
      if (!own || !el.getClientRects().length) continue;
      const st = getComputedStyle(el);
      if (st.visibility === 'hidden' || st.display === 'none') continue;
      if (parseFloat(st.opacity) < 0.1) continue;
      n++;
      const r = window.lynxlabContrast(el);
      min = Math.min(min, r);
      if (r < 4.5 && worst.length < 6) {
        worst.push({text: el.textContent.trim().slice(0, 50), ratio: +r.toFixed(2),
                    color: st.color, tag: el.tagName});
      }
    }
    return {checked: n, min: n ? +min.toFixed(2) : null, worst: worst};
  };
  window.figuresShown = () => Array.from(document.querySelectorAll('main .cell_output img'))
    .filter(i => !i.closest('.lynxlab-meshcat'))
    .map(i => {
      const fig = i.closest('figure');
      const cap = fig && fig.querySelector('figcaption');
      const st = getComputedStyle(i);
      const shown = i.getBoundingClientRect().width - parseFloat(st.paddingLeft)
        - parseFloat(st.paddingRight) - parseFloat(st.borderLeftWidth)
        - parseFloat(st.borderRightWidth);
      return {src: i.getAttribute('src'), alt: i.getAttribute('alt') || '',
              natural: i.naturalWidth, shown: shown, viewport: window.innerWidth,
              right: i.getBoundingClientRect().right,
              caption: cap ? cap.textContent.trim().slice(0, 200) : null,
              zoom: i.dataset.lynxlabZoom === '1'};
    });
  window.overflowing = async () => {
    const t0 = Date.now();
    while (document.documentElement.dataset.lynxlabCues !== 'done' && Date.now() - t0 < 5000) {
      await new Promise(r => setTimeout(r, 50));
    }
    const sel = 'main pre, main div.cell_output .output, main mjx-container[display="true"], '
      + 'main .pst-scrollable-table-container, main .table-wrapper, main div.math, main table';
    const cut = [], wrapped = [];
    for (const el of document.querySelectorAll(sel)) {
      if (!el.getClientRects().length || el.closest('.lynxlab-meshcat')) continue;
      const wide = el.scrollWidth > el.clientWidth + 1;
      const marked = el.closest('.lynxlab-scrolls') || el.querySelector('.lynxlab-scrolls');
      const name = typeof el.className === 'string' && el.className ? el.className : el.tagName;
      const label = () => name
        + ': ' + el.textContent.trim().slice(0, 60).replace(/\s+/g, ' ');
      if (wide && !marked && getComputedStyle(el).overflowX !== 'visible') cut.push(label());
      // text a cell prints wraps: its results are never beyond the right edge
      if (wide && el.matches('.output.stream pre, .output.text_plain pre')) wrapped.push(label());
    }
    // and nothing sticks out of the page sideways
    const page = document.documentElement.scrollWidth > window.innerWidth + 1;
    return {cut: cut.slice(0, 8), ncut: cut.length, unwrapped: wrapped.slice(0, 5),
            pageWider: page, cues: document.documentElement.dataset.lynxlabCues || null};
  };
  // a figure over the right margin's "Contents" box while that box shows: its entries
  // are cut off by the figure (lynxlab-book.js fades the box out instead)
  window.tocCut = async () => {
    const toc = document.querySelector('.bd-sidebar-secondary');
    if (!toc || !toc.getClientRects().length) return [];
    const inner = toc.querySelector('.sidebar-secondary-items') || toc;
    if (!inner.textContent.trim()) return [];
    const box = () => inner.getBoundingClientRect();
    // the figures that reach into the margin's column: each is scrolled to where the
    // sticky box sits, then the box must have faded out
    const wide = Array.from(document.querySelectorAll('main .cell_output img')).filter(i => {
      const f = i.getBoundingClientRect(), r = box();
      return f.width > 0 && f.right > r.left && f.left < r.right;
    }).slice(0, 3);
    const cut = [];
    for (const img of wide) {
      window.scrollTo(0, window.scrollY + img.getBoundingClientRect().top - box().top - 20);
      // a headless page draws no frames, so the browser's own scroll event may not come
      window.dispatchEvent(new Event('scroll'));
      await new Promise(res => setTimeout(res, 50));
      const f = img.getBoundingClientRect(), r = box();
      const over = f.bottom > r.top && f.top < r.bottom && r.height > 0;
      if (over && parseFloat(getComputedStyle(toc).opacity) > 0.1) {
        cut.push((img.getAttribute('src') || '').slice(-24));
      }
    }
    window.scrollTo(0, 0);
    return cut;
  };
  window.pageWeight = () => {
    const nav = performance.getEntriesByType('navigation')[0];
    let bytes = nav ? (nav.decodedBodySize || nav.encodedBodySize) : 0;
    const big = [];
    for (const r of performance.getEntriesByType('resource')) {
      const b = r.decodedBodySize || r.encodedBodySize || 0;
      bytes += b;
      const file = r.name.split('/').slice(-2).join('/');
      if (b > 200000) big.push(`${file}: ${Math.round(b / 1024)} KB`);
    }
    return {bytes: bytes, big: big};
  };
})();
"""

#: the same checks of contrast in dark mode (the theme's data-theme, as its switch sets it)
DARK_JS = r"""
() => {
  const st = document.createElement('style');
  st.textContent = '*, *::before, *::after { transition: none !important; }';
  document.head.append(st);
  document.documentElement.dataset.theme = 'dark';
  document.documentElement.dataset.mode = 'dark';
  const out = contrastOf();
  document.documentElement.dataset.theme = 'light';
  document.documentElement.dataset.mode = 'light';
  return out;
}
"""


def _pages(html: Path) -> list[str]:
    """Every page a reader can land on (not the root redirect to the landing page)."""
    out = []
    for p in sorted(html.rglob("*.html")):
        rel = p.relative_to(html).as_posix()
        if rel.startswith(SKIP_DIRS) or 'http-equiv="Refresh"' in p.read_text()[:2000]:
            continue
        out.append(rel)
    return out


def _slug(rel: str) -> str:
    return re.sub(r"[^A-Za-z0-9]+", "_", rel.removesuffix(".html")).strip("_")


@pytest.fixture(scope="module")
def reports(built_book):
    """Open every page once; return {page: what it showed and what went wrong}."""
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    out = {}
    with Browser() as browser, serve_dir(built_book) as base:
        # one page for the whole pass: its HTTP cache keeps MathJax and the theme parsed
        page = browser.page(1280, 900)
        for rel in _pages(built_book):
            page.errors, page.failed, page.blocked = [], [], []
            try:
                page.goto(base + rel)
                page.page.evaluate(HELPERS_JS)
                info = page.page.evaluate(PAGE_JS)
                info["dark"] = page.page.evaluate(DARK_JS)
                name = rel.removesuffix(".html")
                if name in TUNER_PAGES or info["scenes"]:
                    info["shots"] = _screenshots(page, rel, info)
                info.update(errors=page.errors, failed=page.failed, blocked=page.blocked)
            except Exception as exc:  # recorded: one bad page must not hide the others
                info = {"errors": [*page.errors, f"harness: {type(exc).__name__}: {exc}"],
                        "failed": page.failed, "blocked": page.blocked, "images": 0,
                        "broken": [], "raw": [], "maths": 0, "untypeset": 0, "merror": 0,
                        "padding": None, "emptyCols": [], "scenes": 0, "figureText": 0,
                        "tocCut": [],
                        "shots": [], "figures": [], "outputs": [], "weight": None,
                        "overflow": {"cut": [], "ncut": 0, "unwrapped": [], "pageWider": False,
                                     "cues": None},
                        "contrast": {"checked": 0, "min": None, "worst": []},
                        "dark": {"checked": 0, "min": None, "worst": []}}
            out[rel] = info
        page.close()
    (SCREENSHOTS / "pages.json").write_text(json.dumps(out, indent=1))
    return out


def _screenshots(page, rel: str, info: dict) -> list[dict]:
    """Screenshots of the first figure and of every 3D scene; their pixel statistics."""
    shots = []
    targets = [(".cell_output img", 0)] if info["images"] else []
    targets += [(".lynxlab-meshcat", k) for k in range(min(info["scenes"], 4))]
    for sel, k in targets:
        if sel == ".lynxlab-meshcat":
            # a scene starts when it is scrolled near the screen (lazy viewers)
            page.page.locator(sel).nth(k).scroll_into_view_if_needed()
            page.wait_for("(()=>{const b=document.querySelectorAll('.lynxlab-meshcat')"
                          f"[{k}]; return b && b.getAttribute('data-lynxlab-rendered-at')}})()",
                          timeout=60)
            page.pump(0.3)
        box = page.box(sel, k)
        path = SCREENSHOTS / f"{_slug(rel)}__{'scene' if 'meshcat' in sel else 'figure'}{k}.png"
        png = page.page.locator(sel).nth(k).screenshot()
        path.write_bytes(png)
        shots.append({"path": str(path), "selector": sel, "index": k, "box": box,
                      **non_blank(png_pixels(png))})
    page.screenshot(path=SCREENSHOTS / f"{_slug(rel)}.png")
    return shots


def test_every_page_was_opened(reports, built_book):
    # every page of the toc: the notebooks and markdown sources under book/ (the API
    # reference is one page per section) -- and each of them was opened
    # (book/errata/*.md are included into the errata page, not pages of their own)
    sources = [p for p in (ROOT / "book").rglob("*") if p.suffix in (".ipynb", ".md")
               and "_ext" not in p.parts and p.parent.name != "errata"]
    expected = {p.relative_to(ROOT).with_suffix(".html").as_posix() for p in sources}
    missing = sorted(expected - set(reports))
    assert not missing, missing
    assert len(reports) >= 70 and "book/01_introduction.html" in reports


def test_no_console_errors(reports):
    bad = {p: r["errors"] for p, r in reports.items() if r["errors"]}
    assert not bad, f"console errors on {len(bad)} pages: {dict(list(bad.items())[:8])}"


def test_no_network_and_no_failed_requests(reports):
    blocked = {p: r["blocked"] for p, r in reports.items() if r["blocked"]}
    failed = {p: r["failed"] for p, r in reports.items() if r["failed"]}
    assert not blocked, f"pages that need the network: {dict(list(blocked.items())[:8])}"
    assert not failed, f"failed requests: {dict(list(failed.items())[:8])}"


def test_every_figure_is_an_image_on_its_page(reports, executed_notebooks):
    short, total = [], 0
    for nb in sorted(executed_notebooks.rglob("*.ipynb")):
        rel = nb.relative_to(executed_notebooks).with_suffix(".html").as_posix()
        cells = json.loads(nb.read_text(encoding="utf-8"))["cells"]
        produced = sum(1 for c in cells for o in c.get("outputs", [])
                       if any(k.startswith("image/") for k in o.get("data", {})))
        shown = reports[rel]["images"]
        total += shown
        if shown < produced or reports[rel]["broken"]:
            short.append(f"{rel}: {produced} figures, {shown} images, "
                         f"broken {reports[rel]['broken']}")
    assert not short, short
    assert total >= 58, f"{total} images in the whole book"
    reprs = [p for p, r in reports.items() if r["figureText"]]
    assert not reprs, f"pages that print '<Figure size ...>' instead of a figure: {reprs}"


def test_maths_is_typeset_offline(reports):
    raw = {p: r["raw"] for p, r in reports.items() if r["raw"]}
    untypeset = {p: r["untypeset"] for p, r in reports.items() if r["untypeset"]}
    errors = {p: r["merror"] for p, r in reports.items() if r["merror"]}
    assert not raw, f"raw TeX left on {len(raw)} pages: {dict(list(raw.items())[:6])}"
    assert not untypeset, f"maths elements MathJax did not typeset: {untypeset}"
    assert not errors, f"TeX errors: {errors}"
    assert sum(r["maths"] for r in reports.values()) > 1000


def test_tables_are_readable(reports):
    tight = {p: r["padding"] for p, r in reports.items()
             if r["padding"] is not None and r["padding"] < 4}
    empty = {p: r["emptyCols"] for p, r in reports.items() if r["emptyCols"]}
    assert not tight, f"table cells without padding (px): {tight}"
    assert not empty, f"table columns with neither header nor values: {empty}"


@pytest.mark.parametrize("name", TUNER_PAGES)
def test_tuner_page_shows_its_default_figure(reports, name):
    r = reports[f"{name}.html"]
    assert r["images"] >= 1, f"{name}: no figure"
    shot = r["shots"][0]
    assert shot["box"]["width"] > 300 and shot["box"]["height"] > 200, shot
    assert shot["ink"] > 0.03 and shot["colours"] > 30, shot  # curves and text, not blank


def test_3d_pages_show_their_scenes(reports):
    pages = {p: r for p, r in reports.items() if r["scenes"]}
    assert "book/02_kinematics_and_modelling/04_arm_in_3d.html" in pages
    for p, r in pages.items():
        for shot in r["shots"]:
            if shot["selector"] == ".lynxlab-meshcat":
                assert shot["colours"] > 30 and shot["std"] > 10, (p, shot)


def test_screenshots_are_left_for_a_person(reports):
    files = sorted(SCREENSHOTS.glob("*.png"))
    assert len(files) >= 6, files
    assert all(f.stat().st_size > 5000 for f in files)


# -- issue 22: a book that reads well on every screen ------------------------------------
def _png_font_px(built_book: Path, page_rel: str, src: str) -> float | None:
    """The most common text size of a figure, image pixels (its PNG's lynxlab:font_px)."""
    from PIL import Image

    path = (built_book / page_rel).parent / unquote(urlsplit(src).path)
    if path.suffix == ".svg":  # Dublin Core keywords (lynxlab.viz.figure_text.svg_metadata)
        m = re.search(r"lynxlab:font_px=([0-9.]+)", path.read_text(errors="replace")[:20000])
        return float(m.group(1)) if m else None
    try:
        with Image.open(path) as im:
            value = getattr(im, "text", {}).get("lynxlab:font_px")
    except OSError:
        return None
    return float(value) if value else None


def test_text_in_outputs_captions_and_tables_has_contrast_in_light_and_dark(reports):
    bad = {}
    for p, r in reports.items():
        for mode in ("contrast", "dark"):
            c = r[mode]
            if c["min"] is not None and c["min"] < MIN_CONTRAST:
                bad[f"{p} ({'light' if mode == 'contrast' else 'dark'})"] = c["worst"]
    checked = sum(r["contrast"]["checked"] + r["dark"]["checked"] for r in reports.values())
    assert checked > 1000, f"only {checked} text elements checked"
    assert not bad, (f"text below {MIN_CONTRAST}:1 on {len(bad)} pages: "
                     f"{dict(list(bad.items())[:6])}")


def test_every_figure_is_numbered_with_a_caption_and_a_description(reports):
    bad = []
    for p, r in reports.items():
        for f in r["figures"]:
            alt, cap = f["alt"], f["caption"] or ""
            pathlike = "_images/" in alt or re.search(r"\.(png|svg|jpe?g)$", alt)
            if (not re.match(r"Figure \d+(\.\d+)*", cap) or pathlike
                    or alt == UNDESCRIBED or len(alt) < 20):
                bad.append(f"{p}: caption {cap[:60]!r}, alt {alt[:60]!r}")
    assert sum(len(r["figures"]) for r in reports.values()) >= 58
    assert not bad, f"{len(bad)} figures without number, caption or description: {bad[:8]}"


def test_figures_are_legible_on_screen_and_open_full_size(reports, built_book):
    small, unmeasured, no_zoom = [], [], []
    for p, r in reports.items():
        for f in r["figures"]:
            if not f["zoom"]:
                no_zoom.append(f"{p}: {f['src']}")
            px = _png_font_px(built_book, p, f["src"])
            if px is None or not f["natural"]:
                unmeasured.append(f"{p}: {f['src']}")
                continue
            on_screen = px * min(1.0, f["shown"] / f["natural"])
            if on_screen < MIN_FIGURE_TEXT_PX:
                small.append(f"{p}: {f['src'][-16:]} text {on_screen:.1f} px "
                             f"(shown {f['shown']:.0f} of {f['natural']} px)")
            if f["right"] > f["viewport"] + 1:
                small.append(f"{p}: {f['src'][-16:]} runs off the window")
    assert not no_zoom, f"figures that do not open full size: {no_zoom[:6]}"
    assert not unmeasured, f"figures without a recorded text size: {unmeasured[:6]}"
    assert not small, f"{len(small)} figures with text below {MIN_FIGURE_TEXT_PX} px: {small}"


def test_no_figure_cuts_off_the_contents_box(reports):
    """A figure wider than the column may use the right margin at 1280 px; the sticky
    "Contents" box there must not show its entries cut by it (it fades out instead)."""
    cut = {p: r["tocCut"] for p, r in reports.items() if r.get("tocCut")}
    assert not cut, f"figures over a visible Contents box: {cut}"


def test_nothing_is_cut_off_silently(reports):
    cut = {p: r["overflow"]["cut"] for p, r in reports.items() if r["overflow"]["ncut"]}
    unwrapped = {p: r["overflow"]["unwrapped"] for p, r in reports.items()
                 if r["overflow"]["unwrapped"]}
    wider = [p for p, r in reports.items() if r["overflow"]["pageWider"]]
    nocue = [p for p, r in reports.items() if r["overflow"]["cues"] != "done"]
    assert not nocue, f"pages where lynxlab-book.js did not run: {nocue[:6]}"
    assert not cut, f"wider than their box with no scroll cue: {dict(list(cut.items())[:6])}"
    assert not unwrapped, f"text outputs that do not wrap: {dict(list(unwrapped.items())[:6])}"
    assert not wider, f"pages wider than the window: {wider}"


def test_no_output_is_a_raw_dataclass_repr(reports):
    raw = {p: [RAW_REPR.search(t).group(0) + "..." for t in r["outputs"] if RAW_REPR.search(t)]
           for p, r in reports.items()}
    raw = {p: v for p, v in raw.items() if v}
    assert not raw, f"raw reprs printed as results: {raw}"


def test_first_view_of_every_page_is_light(reports):
    heavy = {p: (round(r["weight"]["bytes"] / 1e6, 2), r["weight"]["big"])
             for p, r in reports.items()
             if r["weight"]
             and r["weight"]["bytes"] > MAX_FIRST_VIEW_BYTES}
    measured = [r["weight"]["bytes"] for r in reports.values() if r["weight"]]
    assert measured and min(measured) > 50_000, "page weight not measured"
    assert not heavy, f"first view above {MAX_FIRST_VIEW_BYTES / 1e6} MB: {heavy}"


def test_the_book_ships_no_source_maps_nor_fontawesome_script(built_book):
    maps = sorted(p.relative_to(built_book).as_posix() for p in built_book.rglob("*.map"))
    assert not maps, maps
    assert not (built_book / "_static" / "scripts" / "fontawesome.js").exists()
    page = (built_book / "book" / "03_pid_control.html").read_text(encoding="utf-8")
    assert "searchindex.js" not in page and "fontawesome" not in page
    assert "searchindex.js" in (built_book / "search.html").read_text(encoding="utf-8")


@pytest.fixture(scope="module")
def phone_reports(built_book):
    """A few pages read on a phone (390 px wide), in dark mode."""
    out = {}
    with Browser() as browser, serve_dir(built_book) as base:
        page = browser.page(390, 844)
        page.page.emulate_media(color_scheme="dark")
        for rel in PHONE_PAGES:
            page.goto(base + rel)
            page.page.evaluate(HELPERS_JS)
            page.page.evaluate("Promise.all(Array.from(document.querySelectorAll("
                               "'.cell_output img')).map(i => { i.loading = 'eager'; "
                               "return i.complete ? null : new Promise(r => { i.onload = r; "
                               "i.onerror = r; }); }))")
            out[rel] = {"overflow": page.page.evaluate("overflowing()"),
                        "figures": page.page.evaluate("figuresShown()"),
                        "contrast": page.page.evaluate("contrastOf()"),
                        "theme": page.eval("document.documentElement.dataset.theme")}
            page.screenshot(path=SCREENSHOTS / f"phone_dark__{_slug(rel)}.png")
        page.close()
    return out


def test_pages_read_on_a_phone_in_dark_mode(phone_reports):
    for p, r in phone_reports.items():
        assert r["theme"] == "dark", p  # the theme followed the system setting
        assert not r["overflow"]["ncut"], (p, r["overflow"]["cut"])
        assert not r["overflow"]["pageWider"], p
        assert all(f["right"] <= f["viewport"] + 1 and f["zoom"] for f in r["figures"]), p
        assert r["contrast"]["min"] is None or r["contrast"]["min"] >= MIN_CONTRAST, (
            p, r["contrast"]["worst"])


def test_many_panel_figures_are_legible_on_a_phone(phone_reports, built_book):
    """6.2's ten panels were a 2 x 5 strip at 1390 px (text 3.6 px on a phone); laid out a
    row per joint its text stays >= MIN_PHONE_FIGURE_TEXT_PX at 390 px."""
    small, many = [], 0
    for p, r in phone_reports.items():
        for f in r["figures"]:
            m = re.match(r"A figure with (\d+) panels", f["alt"])
            px = _png_font_px(built_book, p, f["src"])
            if not m or int(m.group(1)) < MANY_PANELS or px is None or not f["natural"]:
                continue
            many += 1
            on_screen = px * min(1.0, f["shown"] / f["natural"])
            if on_screen < MIN_PHONE_FIGURE_TEXT_PX:
                small.append(f"{p}: {f['src'][-16:]} text {on_screen:.1f} px "
                             f"(shown {f['shown']:.0f} of {f['natural']} px)")
    assert many >= 1, "no many-panel figure on the phone pages"
    assert not small, f"many-panel figures with text below {MIN_PHONE_FIGURE_TEXT_PX} px: {small}"


def test_a_figure_opens_full_size_and_closes(built_book):
    with Browser() as browser, serve_dir(built_book) as base:
        page = browser.page(390, 844)
        page.goto(base + "book/06_results/02_flc_on_the_arm.html")
        img = page.page.locator("figure.lynxlab-output-figure img").first
        img.scroll_into_view_if_needed()
        small = img.bounding_box()["width"]
        img.click()
        big = page.page.locator(".lynxlab-lightbox img")
        big.wait_for()
        natural = page.eval("document.querySelector('.lynxlab-lightbox img').naturalWidth")
        assert big.bounding_box()["width"] >= natural > small
        page.page.keyboard.press("Escape")
        assert page.page.locator(".lynxlab-lightbox").count() == 0
        assert not page.errors, page.errors
        page.close()
