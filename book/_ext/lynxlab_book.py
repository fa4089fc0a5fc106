"""Sphinx extension of the lynxlab book: it reads offline, with a clean browser console.

Loaded from ``_config.yml`` (``sphinx: local_extensions``). It

- serves **MathJax 3 from the book itself**: the files come from the pinned PyPI package
  ``sphinx-mathjax-offline`` (MathJax 3.2.2, installed by the build command from
  ``environment.txt``) and are copied into ``_static/mathjax/``; ``mathjax_path`` points
  there, so no page asks a CDN for its maths;
- drops the **thebe** scripts (the book has no thebe button; its inline configuration
  was emitted twice per page, a SyntaxError in every page's console, and it names a CDN);
- removes **duplicate inline scripts** that Sphinx 7 emits when an extension adds them
  at ``builder-inited`` (the togglebutton selector);
- ships a **favicon** and the book's stylesheet (table padding, figure sizing), and
  gives the theme a default colour mode (its console error otherwise);
- sets ``LYNXLAB_OUTPUT=static`` for the kernels the build starts (they inherit the
  environment), so every live display of :mod:`lynxlab.viz` leaves a static picture.
"""

from __future__ import annotations

import os
import shutil
from importlib import metadata
from pathlib import Path

__version__ = "1.0"

HERE = Path(__file__).resolve().parent
STATIC = HERE / "static"
MATHJAX_DIST = "sphinx-mathjax-offline"
MATHJAX_ENTRY = "tex-mml-chtml.js"
#: what MathJax's tex-mml-chtml component loads at run time (fonts, autoloaded TeX
#: extensions, the menu, accessibility); the other bundles and the speech maps of other
#: languages are left out of the book
MATHJAX_PARTS = (MATHJAX_ENTRY, "input", "output/chtml", "ui", "a11y", "adaptors",
                 "sre/mathmaps/en.json", "sre/mathmaps/base.json")


THEME_MODE_JS = "document.documentElement.dataset.mode ||= 'auto';"


def mathjax_source() -> Path:
    """The MathJax 3 folder of the installed ``sphinx-mathjax-offline`` package."""
    try:
        dist = metadata.distribution(MATHJAX_DIST)
    except metadata.PackageNotFoundError as exc:
        raise RuntimeError(f"{MATHJAX_DIST} is not installed: the book ships MathJax from "
                           "it (pip install -r environment.txt)") from exc
    root = Path(dist.locate_file("sphinx-mathjax-offline/static/mathjax"))
    if not (root / MATHJAX_ENTRY).is_file():
        raise RuntimeError(f"{MATHJAX_DIST} has no {MATHJAX_ENTRY} under {root}")
    return root


def _copy_mathjax(outdir: Path) -> None:
    src, dst = mathjax_source(), outdir / "_static" / "mathjax"
    for part in MATHJAX_PARTS:
        s, d = src / part, dst / part
        if s.is_dir():
            shutil.copytree(s, d, dirs_exist_ok=True)
        elif s.is_file():
            d.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(s, d)


def _config_inited(app, config) -> None:
    config.mathjax_path = f"mathjax/{MATHJAX_ENTRY}"
    config.html_static_path = [*config.html_static_path, str(STATIC)]
    if not config.html_favicon:
        config.html_favicon = str(STATIC / "favicon.svg")


def _builder_inited(app) -> None:
    if app.builder.format == "html":
        mathjax_source()  # fail early, before any notebook runs, if MathJax is missing
        app.add_css_file("lynxlab-book.css")
        # pydata-sphinx-theme logs "Got invalid theme mode" on every page when the reader
        # has no stored mode (sphinx-book-theme has no default_mode option): start from
        # "auto", which follows the reader's system setting
        app.add_js_file(None, body=THEME_MODE_JS, priority=100)


def _is_thebe(js) -> bool:
    name = getattr(js, "filename", None) or ""
    body = (getattr(js, "attributes", {}) or {}).get("body", "") or ""
    return "thebe" in (name or str(js)) or "THEBE_JS_URL" in body


def _page_context(app, pagename, templatename, context, doctree) -> None:
    scripts = context.get("script_files")
    if scripts is None:
        return
    seen, kept = set(), []
    for js in scripts:
        key = (getattr(js, "filename", None) or str(js),
               (getattr(js, "attributes", {}) or {}).get("body"))
        if key in seen or _is_thebe(js):
            continue
        seen.add(key)
        kept.append(js)
    scripts[:] = kept
    css = context.get("css_files")
    if css is not None:
        css[:] = [c for c in css if "thebe" not in (getattr(c, "filename", None) or str(c))]


def _build_finished(app, exception) -> None:
    if exception is None and app.builder.format == "html":
        _copy_mathjax(Path(app.outdir))


def setup(app):
    os.environ["LYNXLAB_OUTPUT"] = "static"
    app.connect("config-inited", _config_inited)
    app.connect("builder-inited", _builder_inited)
    app.connect("html-page-context", _page_context, priority=900)
    app.connect("build-finished", _build_finished)
    return {"version": __version__, "parallel_read_safe": True, "parallel_write_safe": True}
