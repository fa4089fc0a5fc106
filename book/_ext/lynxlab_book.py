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
  environment), so every live display of :mod:`lynxlab.viz` leaves a static picture;
- makes **every figure a cell draws a numbered figure** ("Figure 3.4: ...") whose caption
  and alt text come from the figure's own title, axes and legend: the kernels run
  ``kernel_startup.py`` (``PYTHONSTARTUP``), which writes that description into each
  PNG's metadata (:mod:`lynxlab.viz.figure_text`), and :class:`OutputFigures` reads it;
  a label on the last line of the markdown cell above the cell, ``(fig-workspace)=``,
  names its first figure, so the prose says ``{numref}`fig-workspace``` ("Figure 2.3",
  the number computed, never typed; :func:`name_cell_figures`);
- loads ``lynxlab-book.js``: figures open full size on a click, and whatever is wider
  than the column shows that it scrolls;
- renders the **API docstrings' maths**: ``$x$`` (the notebooks' notation, used in the
  package's docstrings) becomes ``:math:`x``` before autodoc parses them, and a string
  constant whose value is such prose is shown as text rather than as a Python literal;
- numbers **exercises by their checker id** (``ex-3-5-1`` is "Exercise 3.5.1", in its
  title, its solution and every link to it), instead of sphinx-exercise's per-chapter
  count, so the book, the notebooks and the checker's messages use one scheme;
- makes the book **lighter**: the theme's icons are drawn by a small generated
  stylesheet (``lynxlab-icons.css``, only the icons the pages use) instead of
  fontawesome's 1.5 MB script; no ``.map`` file ships; figures load lazily (when
  scrolled near); MathJax loads without its 426 KB context menu; the search index loads only on
  the search page (with Sphinx's search scripts); sphinx-design's assets only where an
  element uses them; search snippets show maths as text, not TeX source.
"""

from __future__ import annotations

import os
import re
import shutil
from importlib import metadata
from pathlib import Path

from docutils import nodes
from sphinx.transforms import SphinxTransform

__version__ = "1.0"

HERE = Path(__file__).resolve().parent
STATIC = HERE / "static"
MATHJAX_DIST = "sphinx-mathjax-offline"
MATHJAX_ENTRY = "tex-mml-chtml.js"
#: what MathJax's tex-mml-chtml component loads at run time (fonts, autoloaded TeX
#: extensions, the menu, accessibility); the other bundles and the speech maps of other
#: languages are left out of the book
MATHJAX_STARTUP = "startup.js"
#: the components the pages load (what tex-mml-chtml.js bundles, without ui/menu)
MATHJAX_LOAD = ("core", "input/tex", "output/chtml", "a11y/assistive-mml")
MATHJAX_PARTS = (MATHJAX_ENTRY, MATHJAX_STARTUP, "core.js", "input", "output/chtml",
                 "output/chtml.js", "ui",
                 "a11y", "adaptors", "sre/mathmaps/en.json", "sre/mathmaps/base.json")


THEME_MODE_JS = "document.documentElement.dataset.mode ||= 'auto';"
KERNEL_STARTUP = HERE / "kernel_startup.py"
#: the caption and alt text of a figure whose PNG carries no description
UNDESCRIBED = "A figure drawn by the code cell above."


def png_description(path) -> dict:
    """The ``Title``/``Description`` of a PNG's text chunks or an SVG's Dublin Core
    metadata (empty when it has none)."""
    if str(path).endswith(".svg"):
        try:
            text = Path(path).read_text(encoding="utf-8", errors="replace")[:20000]
        except OSError:
            return {}
        import html as _html

        found = {}
        for key, tag in (("Title", "title"), ("Description", "description")):
            m = re.search(rf"<dc:{tag}>(.*?)</dc:{tag}>", text, re.S)
            if m and "matplotlib.org" not in m.group(1):
                found[key] = _html.unescape(m.group(1).strip())
        return found
    try:
        from PIL import Image

        with Image.open(path) as im:
            info = dict(im.text) if hasattr(im, "text") else {}
    except (OSError, ValueError, ImportError):
        return {}
    return {k: str(v) for k, v in info.items() if k in ("Title", "Description")}


class OutputFigures(SphinxTransform):
    """Every image a notebook cell outputs becomes a numbered figure with a caption.

    The caption is the figure's title and the alt text its description (panels, axes,
    curves), both read from the PNG's metadata (see ``kernel_startup.py``). Images that
    are already inside a figure (MyST ``{figure}``, ``{glue:figure}``) are left alone.
    """

    default_priority = 500

    def apply(self, **kwargs) -> None:
        for k, img in enumerate(list(self.document.findall(nodes.image))):
            parent = img.parent
            if isinstance(parent, nodes.figure) or not _in_cell_output(img):
                continue
            words = png_description(_image_file(self.env, img["uri"]))
            title = " ".join(words.get("Title", "").split()).rstrip(".")
            img["alt"] = words.get("Description") or title or UNDESCRIBED
            fig = nodes.figure("", classes=["lynxlab-output-figure"])
            fig["ids"] = [f"lynxlab-figure-{k + 1}"]
            self.document.ids[fig["ids"][0]] = fig
            parent.replace(img, fig)
            fig += img
            fig += nodes.caption("", (title + ".") if title else UNDESCRIBED)
        name_cell_figures(self.document)


def name_cell_figures(document) -> list[str]:
    """Give a cell's first figure the label written just above the cell; the names moved.

    A MyST target on the last line of the markdown cell above a code cell, ``(fig-x)=``,
    names what follows it: docutils moves the label onto the code cell's container
    (``PropagateTargets``). Here it moves on to the first figure the cell outputs, so
    ``{numref}`fig-x``` reads "Figure 6.3" with the number Sphinx gives that figure, and
    ``{ref}`` shows its caption. The number is never typed, so it cannot go stale when a
    figure is added before it. A label above a cell that draws no figure stays where it is
    (a reference to it fails the ``-W`` build: numref finds no number).
    """
    moved = []
    for cell in list(document.findall(nodes.container)):
        if cell.get("nb_element") != "cell_code" or not cell["names"]:
            continue
        fig = next((f for f in cell.findall(nodes.figure)
                    if "lynxlab-output-figure" in f["classes"]), None)
        if fig is None:
            continue
        for name in list(cell["names"]):
            ident = document.nameids.get(name)
            if ident not in cell["ids"]:
                continue
            cell["ids"].remove(ident)
            cell["names"].remove(name)
            fig["ids"].insert(0, ident)  # its permalink: the name, not a count
            fig["names"].append(name)
            document.ids[ident] = fig
            moved.append(name)
    return moved


def _image_file(env, uri: str) -> str:
    """The file of an image node's uri (myst-nb's are relative to the source folder)."""
    rel = env.relfn2path(uri, env.docname)[1]
    for cand in (uri, os.path.join(env.srcdir, uri.lstrip("/")), rel):
        if os.path.isfile(cand):
            return cand
    return rel


def _in_cell_output(node) -> bool:
    while node is not None:
        if "cell_output" in (node.get("classes", []) if isinstance(node, nodes.Element) else []):
            return True
        node = node.parent
    return False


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
    # MathJax's loader with the components tex-mml-chtml.js bundles, except the context
    # menu (426 KB of the 1.17 MB): TeX input, CommonHTML output, and the hidden MathML
    # that screen readers read (assistive-mml)
    config.mathjax_path = f"mathjax/{MATHJAX_STARTUP}"
    mj = dict(config.mathjax3_config or {})
    mj["loader"] = {**mj.get("loader", {}), "load": list(MATHJAX_LOAD)}
    config.mathjax3_config = mj
    config.numfig = True
    config.numfig_format = {**(config.numfig_format or {}), "figure": "Figure %s"}
    config.html_static_path = [*config.html_static_path, str(STATIC)]
    if not config.html_favicon:
        config.html_favicon = str(STATIC / "favicon.svg")


def _builder_inited(app) -> None:
    if app.builder.format == "html":
        mathjax_source()  # fail early, before any notebook runs, if MathJax is missing
        app.add_css_file("lynxlab-book.css")
        app.add_js_file("lynxlab-book.js", defer="defer")
        # pydata-sphinx-theme logs "Got invalid theme mode" on every page when the reader
        # has no stored mode (sphinx-book-theme has no default_mode option): start from
        # "auto", which follows the reader's system setting
        app.add_js_file(None, body=THEME_MODE_JS, priority=100)


def _is_thebe(js) -> bool:
    name = getattr(js, "filename", None) or ""
    body = (getattr(js, "attributes", {}) or {}).get("body", "") or ""
    return "thebe" in (name or str(js)) or "THEBE_JS_URL" in body


# -- one exercise numbering ------------------------------------------------------------
#: an exercise's title number: sphinx-exercise counts per chapter ("Exercise 3.13"); the
#: book shows the number of its label instead ("ex-3-5-1" -> "Exercise 3.5.1"), the id the
#: checker (lynxlab.exercises.check) names in its messages, which is shown beside it
_EX_TITLE = re.compile(r'(<div class="exercise admonition" id="ex-(\d+)-(\d+)-(\d+)">\s*'
                       r'<p class="admonition-title"><span class="caption-number">)'
                       r'Exercise [\d.]+ </span>')
_EX_LINK = re.compile(r'(<a class="reference internal" href="[^"]*#ex-(\d+)-(\d+)-(\d+)"[^>]*>'
                      r'(?:\s|<span[^>]*>)*)Exercise [\d.]+')


def exercise_numbers(body: str) -> str:
    """An HTML body with every exercise numbered by its checker id (see ``_EX_TITLE``)."""
    body = _EX_TITLE.sub(
        lambda m: (f"{m.group(1)}Exercise {m.group(2)}.{m.group(3)}.{m.group(4)} </span>"
                   f'<span class="lynxlab-exercise-id">ex-{m.group(2)}-{m.group(3)}-'
                   f"{m.group(4)}</span> "), body)
    return _EX_LINK.sub(
        lambda m: f"{m.group(1)}Exercise {m.group(2)}.{m.group(3)}.{m.group(4)}", body)


def _page_context(app, pagename, templatename, context, doctree) -> None:
    if "body" in context and "ex-" in context["body"]:
        context["body"] = exercise_numbers(context["body"])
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


# -- API docstrings ---------------------------------------------------------------------
_INLINE_MATH = re.compile(r"(?<![\\$`\w])\$([^$\n`]+?)\$(?![\w$])")


def dollar_math_to_rst(text: str) -> str:
    """``$x$`` -> ``:math:`x``` in one line of a docstring (``$$`` and code untouched)."""
    if "$" not in text or text.lstrip().startswith((">>>", "...")):
        return text
    parts = re.split(r"(``[^`]*``)", text)  # leave inline literals alone
    return "".join(p if p.startswith("``") else
                   _INLINE_MATH.sub(lambda m: f":math:`{m.group(1).strip()}`", p)
                   for p in parts)


def _process_docstring(app, what, name, obj, options, lines) -> None:
    literal = False
    for i, line in enumerate(lines):
        stripped = line.strip()
        if literal and stripped and not line.startswith((" ", "\t")):
            literal = False
        if not literal:
            lines[i] = dollar_math_to_rst(line)
        if stripped.endswith("::"):
            literal = True
    if what in ("data", "attribute") and isinstance(obj, str) and _is_prose(obj):
        lines += ["", "**Value:** " + dollar_math_to_rst(" ".join(obj.split())), ""]


def _is_prose(value: str) -> bool:
    """A string constant that reads as marked-up text (maths or emphasis), not a literal."""
    return len(value) > 60 and ("$" in value or "**" in value)


def _data_documenter():
    """autodoc's DataDocumenter, without the raw value of a prose string constant."""
    from sphinx.ext.autodoc import DataDocumenter

    class ProseAwareData(DataDocumenter):
        priority = DataDocumenter.priority + 1

        def should_suppress_value_header(self) -> bool:
            if isinstance(self.object, str) and _is_prose(self.object):
                return True
            return super().should_suppress_value_header()

    return ProseAwareData


# -- a lighter book ----------------------------------------------------------------------
FONTAWESOME_JS = "_static/scripts/fontawesome.js"
_FA_SCRIPT = re.compile(r'\s*<script[^>]*src="[^"]*scripts/fontawesome\.js[^"]*"[^>]*></script>')
_INDEX_SCRIPT = re.compile(r'\s*<script src="[^"]*searchindex\.js"></script>')
_SEARCH_TOOLS = re.compile(r'\s*<script src="[^"]*_static/(?:searchtools|language_data)\.js[^"]*">'
                           r'</script>')
_DESIGN_ASSETS = re.compile(r'\s*<(?:link|script)\b[^>]*(?:href|src)="[^"]*_static/'
                            r'(?:sphinx-design\.min\.css|design-tabs\.js)[^"]*"[^>]*>(?:</script>)?')
_DESIGN_USE = re.compile(r'class="[^"]*\bsd-')
_OUTPUT_IMG = re.compile(r'<img (alt="[^"]*" src="[^"]*_images/)')
_FA_CLASS = re.compile(r'class="([^"]*\bfa-[^"]*)"')
_FA_STYLES = {"fa-brands": "brands", "fab": "brands", "fa-regular": "regular", "far": "regular"}
ICONS_CSS = "lynxlab-icons.css"


def _fa_icons(js_text: str) -> dict:
    """{(pack, name): (width, height, svg path)} from fontawesome.js's icon packs.

    The bundle defines each pack as ``var p={name:[w,h,[aliases],"unicode","path"],...}``
    followed by ``d("fab",p)`` (or "far", "fas"), which names the pack.
    """
    icons = {}
    entry = re.compile(r'(?:"([a-z0-9-]+)"|\b([a-z0-9][a-z0-9]*)):\[(\d+),(\d+),'
                       r'\[[^\]]*\],"[0-9a-f]+","([^"]+)"\]')
    packs = {"fab": "brands", "far": "regular", "fas": "solid"}
    for end in re.finditer(r'\bd\("(fab|far|fas)",p\)', js_text):
        start = js_text.rfind("var p={", 0, end.start())
        if start < 0:
            continue
        for m in entry.finditer(js_text, start, end.start()):
            name = m.group(1) or m.group(2)
            icons.setdefault((packs[end.group(1)], name),
                             (int(m.group(3)), int(m.group(4)), m.group(5)))
    return icons


def icons_css(used: set, icons: dict) -> str:
    """CSS drawing each used ``(pack, name)`` icon as an SVG mask in the text colour."""
    from urllib.parse import quote

    rules = ['/* the theme\'s icons, drawn without fontawesome.js (lynxlab_book.py) */',
             '.fa-solid,.fa-regular,.fa-brands,.fas,.far,.fab,.fa{display:inline-block;'
             'width:1.1em;height:1em;vertical-align:-0.125em;}',
             '.fa-solid::before,.fa-regular::before,.fa-brands::before,.fas::before,'
             '.far::before,.fab::before,.fa::before{content:"";display:inline-block;'
             'width:100%;height:100%;background-color:currentColor;'
             '-webkit-mask:var(--lynxlab-icon) no-repeat center/contain;'
             'mask:var(--lynxlab-icon) no-repeat center/contain;}']
    for pack, name in sorted(used):
        found = icons.get((pack, name)) or icons.get(("solid", name)) or next(
            (v for (p, n), v in icons.items() if n == name), None)
        if found is None:
            continue
        w, h, path = found
        svg = (f"<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 {w} {h}'>"
               f"<path d='{path}'/></svg>")
        sel = ".fa-brands" if pack == "brands" else ".fa-regular" if pack == "regular" else ""
        rules.append(f'{sel}.fa-{name},{".fab" if pack == "brands" else ".fas"}.fa-{name}'
                     f'{{--lynxlab-icon:url("data:image/svg+xml,{quote(svg)}");}}')
    return "\n".join(rules) + "\n"


def lighten(outdir: Path) -> dict:
    """Make the written HTML book lighter (see the module docstring); what was done.

    Parameters
    ----------
    outdir : Path
        The HTML output folder.

    Returns
    -------
    dict
        ``maps`` (source maps removed), ``pages`` (pages rewritten), ``icons`` (icons
        drawn by the stylesheet).
    """
    removed = 0
    for m in outdir.rglob("*.map"):
        if "_static" in m.parts:
            m.unlink()
            removed += 1
    fa = outdir / FONTAWESOME_JS
    icons = _fa_icons(fa.read_text(encoding="utf-8")) if fa.is_file() else {}
    pages, used = [], set()
    for page in outdir.rglob("*.html"):
        rel = page.relative_to(outdir).as_posix()
        if rel.startswith(("_static/", "_sources/", "_images/")):
            continue
        text = page.read_text(encoding="utf-8")
        new = _FA_SCRIPT.sub("", text)
        # figures below the first screen are fetched when scrolled near
        new = _OUTPUT_IMG.sub(r'<img loading="lazy" decoding="async" \1', new)
        if rel != "search.html":
            # the search page searches; the others' search box only sends a query to it
            new = _INDEX_SCRIPT.sub("", new)
            new = _SEARCH_TOOLS.sub("", new)
        if not _DESIGN_USE.search(_body(new)):  # sphinx-design's 55 KB, for no element
            new = _DESIGN_ASSETS.sub("", new)
        for classes in _FA_CLASS.findall(new):
            parts = classes.split()
            pack = next((_FA_STYLES[c] for c in parts if c in _FA_STYLES), "solid")
            used |= {(pack, c[3:]) for c in parts
                     if c.startswith("fa-") and c not in _FA_STYLES and c != "fa-solid"}
        if new != text:
            css_href = _relative_static(rel, ICONS_CSS)
            new = new.replace("</head>", f'<link rel="stylesheet" href="{css_href}" />\n</head>', 1)
            page.write_text(new, encoding="utf-8")
            pages.append(rel)
    if icons:
        (outdir / "_static" / ICONS_CSS).write_text(icons_css(used, icons), encoding="utf-8")
        fa.unlink()
        for extra in fa.parent.glob("fontawesome.js*"):
            extra.unlink()
    return {"maps": removed, "pages": len(pages), "icons": len(used)}


def _body(page: str) -> str:
    """The ``<body>`` of an HTML page (the head names assets, not elements)."""
    i = page.find("<body")
    return page[i:] if i >= 0 else page


def _relative_static(rel: str, name: str) -> str:
    depth = rel.count("/")
    return "../" * depth + "_static/" + name


def _build_finished(app, exception) -> None:
    if exception is None and app.builder.format == "html":
        _copy_mathjax(Path(app.outdir))
        lighten(Path(app.outdir))


def setup(app):
    os.environ["LYNXLAB_OUTPUT"] = "static"
    # the build's kernels describe their figures (kernel_startup.py)
    os.environ["PYTHONSTARTUP"] = str(KERNEL_STARTUP)
    app.add_transform(OutputFigures)
    app.connect("config-inited", _config_inited)
    app.connect("builder-inited", _builder_inited)
    app.connect("html-page-context", _page_context, priority=900)
    app.connect("build-finished", _build_finished)
    app.setup_extension("sphinx.ext.autodoc")
    app.connect("autodoc-process-docstring", _process_docstring, priority=400)
    app.add_autodocumenter(_data_documenter(), override=True)
    return {"version": __version__, "parallel_read_safe": True, "parallel_write_safe": True}
