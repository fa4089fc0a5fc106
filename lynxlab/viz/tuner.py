"""One shape for the course's three live tuners (PID §3.5, FLC §4.5, FSC §5.3).

Every tuner is the same pipeline::

    settings (frozen, validated dataclass)
      -> evaluate(settings) -> result (frozen; no display needed)
      -> figure: built once, its artists updated in place
      -> static figure (one PNG)  or  widget panel (controls + the same figure as a PNG)

and is called one way from a notebook: ``PIDTuner().show()`` (a bare ``PIDTuner()`` as
the last line of a cell does the same). Under static output (the book build, see
:func:`lynxlab.viz.context.static_output`) ``show`` displays the default-state figure as
one PNG and one line saying what the live version does; in a live kernel it displays
the controls and the figure, which follows the controls while they are dragged.

**Why it is fast.** The figure is a plain :class:`matplotlib.figure.Figure` (no pyplot,
so no backend ever shows it a second time) drawn with Agg. What changes with the
controls (curves, text boxes, bands) is drawn as *animated* artists over a cached
background: an update costs the simulation, a few ``draw_artist`` calls and one PNG
encoding. The background (axes, ticks, labels, a control surface) is redrawn only when
its key changes -- for example when a response outgrows the axis limits, which are
rounded outward (:func:`nice_limits`) and kept while the curve fits them
(:func:`keep_limits`) so that small moves do not change them; a tuner whose changing
chrome belongs to some axes only names them (``_chrome_axes``), and then only those axes are
redrawn, over the cached rest of the figure. While a slider is dragged,
the values that arrive during an update are merged into one next update
(:meth:`Tuner._on_change`), so the picture never trails a queue of stale values.

**What this module holds**

* :class:`Control` -- one widget of a panel (slider, log slider, toggle, dropdown, box);
* :class:`Tuner` -- the base class;
* the axis helpers :func:`nice_limits`, :func:`nice_ceil`.

The settings dataclasses validate their fields with :mod:`lynxlab.checks`
(``store_real_fields``, ``field_range``, ``field_choice``, ``field_bool``,
``field_int``, ``field_samples``).
"""

from __future__ import annotations

import io
import math
import struct
import time
import zlib
from dataclasses import dataclass, fields, replace
from typing import Any, ClassVar

from . import context

__all__ = ["Control", "Tuner", "MAX_SAMPLES", "nice_limits", "nice_ceil", "keep_limits",
           "rgb_png"]

#: largest ``t_end / dt`` a tuner run may ask for (the engine's own cap is 2e7)
MAX_SAMPLES = 200_000
#: how to get the live version (shown under every static tuner figure)
HOW_TO_GO_LIVE = ("open this page as a notebook in JupyterLab (<code>python3 tasks.py lab</code>) "
                  "or with the Binder launch button, and run the cells")


# -- axis helpers ----------------------------------------------------------------------
def nice_ceil(x: float, steps: tuple = (1.0, 2.0, 5.0)) -> float:
    """The smallest ``m x 10^k`` (``m`` in ``steps``) that is >= ``x`` (1 for ``x`` <= 0).

    Parameters
    ----------
    x : float
        A positive magnitude.
    steps : tuple of float
        Mantissas in [1, 10), increasing (coarser ladders change less often).
    """
    if not x > 0 or not math.isfinite(x):
        return 1.0
    e = math.floor(math.log10(x))
    for m in (*steps, 10.0):
        if m * 10.0**e >= x * (1 - 1e-12):
            return m * 10.0**e
    return 10.0 ** (e + 1)


def nice_limits(lo: float, hi: float, pad: float = 0.05) -> tuple[float, float]:
    """Axis limits around ``[lo, hi]``, padded and rounded outward to a coarse grid.

    The grid step is a 1-2-5 number near a tenth of the span, so a curve that moves a
    little keeps the same limits (and the tuner keeps its cached background).

    Parameters
    ----------
    lo, hi : float
        Data range (finite).
    pad : float
        Fraction of the span added on each side before rounding.
    """
    if not (math.isfinite(lo) and math.isfinite(hi)):
        return (-1.0, 1.0)
    if hi < lo:
        lo, hi = hi, lo
    span = hi - lo or max(abs(hi), 1.0)
    step = nice_ceil(span / 8.0)
    a = math.floor((lo - pad * span) / step) * step
    b = math.ceil((hi + pad * span) / step) * step
    return (float(a), float(b))


def keep_limits(current, lo: float, hi: float, fill: float = 0.4) -> tuple[float, float]:
    """``current`` if ``[lo, hi]`` fits in it and spans at least ``fill`` of it, else
    :func:`nice_limits` ``(lo, hi)``.

    While a slider is dragged the response changes a little at every step; recomputing the
    limits each time would redraw the whole background (ticks, labels: most of an update's
    cost) whenever a rounded limit flips. With this hysteresis the axes change only when
    the curve leaves them or shrinks to a small part of them.

    Parameters
    ----------
    current : (float, float) or None
        The limits now on the axes (None: none yet).
    lo, hi : float
        Data range (finite).
    fill : float
        Smallest fraction of the current span the data must cover to keep it.
    """
    if current is not None and math.isfinite(lo) and math.isfinite(hi):
        a, b = current
        if a <= min(lo, hi) and max(lo, hi) <= b and abs(hi - lo) >= fill * (b - a):
            return current
    return nice_limits(lo, hi)


# -- the live picture ------------------------------------------------------------------
def _png_chunk(tag: bytes, data: bytes) -> bytes:
    return (struct.pack(">I", len(data)) + tag + data
            + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF))


def rgb_png(rgba, level: int = 1) -> bytes:
    """A PNG (8-bit RGB, no filter, zlib ``level``) of an ``(h, w, 4)`` RGBA pixel buffer.

    The live picture is re-encoded at every slider step; written directly -- each row its
    filter byte 0 and its pixels, one zlib stream -- it costs ~60 % of Pillow's encoder
    (whose adaptive row filters compress a little better), for the same pixels.

    Parameters
    ----------
    rgba : buffer or ndarray (h, w, 4) of uint8
        The pixels (e.g. an Agg canvas's ``buffer_rgba()``); alpha is dropped.
    level : int
        zlib compression level, 0..9.
    """
    import numpy as np

    a = np.asarray(rgba)
    if a.ndim != 3 or a.shape[2] != 4 or a.dtype != np.uint8:
        raise ValueError(f"rgba must be an (h, w, 4) uint8 buffer, got shape {a.shape}, "
                         f"dtype {a.dtype}")
    h, w = a.shape[:2]
    rows = np.zeros((h, 1 + 3 * w), dtype=np.uint8)  # column 0: the filter byte (none)
    rows[:, 1:] = a[:, :, :3].reshape(h, 3 * w)
    header = struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)  # 8 bits, RGB, no interlace
    return (b"\x89PNG\r\n\x1a\n" + _png_chunk(b"IHDR", header)
            + _png_chunk(b"IDAT", zlib.compress(rows.tobytes(), level)) + _png_chunk(b"IEND", b""))


# -- the controls ----------------------------------------------------------------------
@dataclass(frozen=True)
class Control:
    """One widget of a tuner panel, bound to one settings field.

    Parameters
    ----------
    name : str
        The settings field it sets.
    label : str
        What the reader sees beside it (with the unit).
    kind : str
        ``"slider"``, ``"log"`` (log-scale slider; ``lo``/``hi`` are exponents of 10),
        ``"toggle"`` (buttons), ``"dropdown"`` or ``"check"`` (checkbox).
    lo, hi, step : float, optional
        Slider range and step, in the widget's unit.
    options : tuple, optional
        ``(label, value)`` pairs for toggles and dropdowns.
    scale : float
        Settings value = widget value x ``scale`` (e.g. 1e-3 for a slider in ms).
    fmt : str, optional
        Readout format of a slider (e.g. ``".3f"``).
    """

    name: str
    label: str
    kind: str = "slider"
    lo: float | None = None
    hi: float | None = None
    step: float | None = None
    options: tuple = ()
    scale: float = 1.0
    fmt: str | None = None

    def __post_init__(self):
        kinds = ("slider", "log", "toggle", "dropdown", "check")
        if self.kind not in kinds:
            raise ValueError(f"kind must be one of {list(kinds)}, got {self.kind!r}")
        if self.kind in ("slider", "log") and None in (self.lo, self.hi, self.step):
            raise ValueError(f"Control {self.name!r}: a {self.kind} needs lo, hi and step")
        if self.kind in ("toggle", "dropdown") and not self.options:
            raise ValueError(f"Control {self.name!r}: a {self.kind} needs options")

    def widget(self, value):
        """The ipywidget for this control, set to the settings ``value``.

        Parameters
        ----------
        value : object
            The settings field's current value (SI).
        """
        import ipywidgets as W

        style = {"description_width": "initial"}
        layout = W.Layout(width="300px")
        if self.kind == "check":
            return W.Checkbox(value=bool(value), description=self.label, indent=False)
        if self.kind == "toggle":
            return W.ToggleButtons(options=list(self.options), value=value,
                                   description=self.label, style={**style, "button_width": "84px"})
        if self.kind == "dropdown":
            return W.Dropdown(options=list(self.options), value=value, description=self.label,
                              style=style, layout=layout)
        common = dict(description=self.label, continuous_update=True, style=style, layout=layout,
                      step=self.step, min=self.lo, max=self.hi)
        if self.fmt:
            common["readout_format"] = self.fmt
        if self.kind == "log":
            return W.FloatLogSlider(value=float(value), base=10, **common)
        return W.FloatSlider(value=float(value) / self.scale, **common)

    def to_setting(self, value):
        """The settings value for a widget ``value``.

        Parameters
        ----------
        value : object
            What the widget holds.
        """
        if self.kind == "slider":
            return float(value) * self.scale
        if self.kind == "log":
            return float(value)
        return value


# -- the base class --------------------------------------------------------------------
class Tuner:
    """Base of the live tuners: settings -> :meth:`evaluate` -> result -> figure -> display.

    A subclass sets the class attributes and writes three methods:

    * ``evaluate(settings)`` -- the run (no display; also a module-level function);
    * ``_build(fig)`` -- create the axes and artists once; put the artists that change
      with the settings in ``self._animated``, and text that changes with them in
      ``self._static_only`` (drawn on the static figure; the live panel shows the same
      numbers as HTML, :meth:`status`, because re-rendering text glyphs on every
      update would cost more than the simulation);
    * ``_draw(settings, result)`` -- update those artists in place and return a key (any
      hashable) of everything else on the figure (limits, titles, a surface): when the key
      changes, the background is redrawn.

    Parameters
    ----------
    settings : dataclass, optional
        Initial settings, an instance of ``settings_type`` (default
        :meth:`default_settings`).
    **changes
        Fields to change on top of ``settings`` (validated like the dataclass).

    Examples
    --------
    >>> from lynxlab.viz.pid_tuner import PIDTuner
    >>> tu = PIDTuner()                      # doctest: +SKIP
    >>> tu.update(Kp=20.0).stable            # doctest: +SKIP
    True
    >>> tu.show()                            # doctest: +SKIP
    """

    #: the frozen settings dataclass
    settings_type: ClassVar[type]
    #: the panel's widgets, in display order
    controls: ClassVar[tuple[Control, ...]] = ()
    #: controls per column in the panel
    controls_per_column: ClassVar[int] = 4
    #: figure size, inches
    figsize: ClassVar[tuple[float, float]] = (8.0, 6.0)
    #: resolution of the live picture (and of the static one)
    live_dpi: ClassVar[int] = 80
    static_dpi: ClassVar[int] = 100
    #: one sentence: what the live panel lets the reader do
    live_note: ClassVar[str] = "the live version has sliders"

    def __init__(self, settings=None, **changes):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        s = self.default_settings() if settings is None else settings
        if not isinstance(s, self.settings_type):
            raise TypeError(f"settings must be a {self.settings_type.__name__}, "
                            f"got {type(s).__name__}")
        self.settings = self._changed(s, changes)
        self.figure = Figure(figsize=self.figsize, dpi=self.live_dpi)
        self._canvas = FigureCanvasAgg(self.figure)
        self._animated: list = []
        self._static_only: list = []
        self._bg = None
        self._bg_key: Any = None
        # a second cached layer under the curves (see render): artists drawn over the
        # "chrome" (axes, ticks, labels) and cached with it; the chrome is redrawn only
        # when self._chrome_key changes
        self._layer: list = []
        self._chrome = None
        self._chrome_key: Any = None
        self._chrome_drawn: Any = None
        # the axes whose chrome the chrome key describes, if only they change (see render):
        # a new key redraws just their part of the cached chrome, not the whole figure
        self._chrome_axes: tuple = ()
        self._layer_key: Any = None  # what the layer shows (see _reuse_layer)
        self._fixed_boxes = None
        self._key: Any = None
        self._image = None  # the panel's ipywidgets.Image, once built
        self._status = None
        self.widgets_by_name: dict = {}
        self.result = None
        self._pending: dict = {}  # control values not yet applied (see _on_change)
        self._scheduled = False
        #: control events received, and updates run for them (a burst is coalesced)
        self.n_events = self.n_updates = 0
        #: wall time of the last update run from the controls, s (simulate + draw + PNG)
        self.update_seconds = float("nan")
        self._build(self.figure)
        for a in (*self._animated, *self._static_only):
            a.set_animated(True)
        self.update()

    # -- to be written by a subclass -------------------------------------------------
    @classmethod
    def default_settings(cls):
        """The default settings (what the static book shows)."""
        return cls.settings_type()

    def evaluate(self, settings):  # pragma: no cover - abstract
        """Run the tuner's simulation for ``settings``; return its frozen result.

        Parameters
        ----------
        settings : dataclass
            An instance of ``settings_type``.
        """
        raise NotImplementedError

    def _build(self, fig):  # pragma: no cover - abstract
        raise NotImplementedError

    def _draw(self, settings, result):  # pragma: no cover - abstract
        raise NotImplementedError

    def status(self, result) -> str:
        """HTML shown above the live picture: the numbers of the static figure's text boxes.

        Parameters
        ----------
        result : object
            What :meth:`evaluate` returned.
        """
        return ""

    # -- the pipeline ----------------------------------------------------------------
    def _changed(self, s, changes):
        if not changes:
            return s
        names = {f.name for f in fields(s)}
        unknown = sorted(set(changes) - names)
        if unknown:
            raise TypeError(f"unknown setting(s) {unknown}; known: {sorted(names)}")
        return replace(s, **changes)

    def update(self, **changes):
        """Change settings, re-run :meth:`evaluate`, update the figure in place.

        Parameters
        ----------
        **changes
            Settings fields to change (validated; unknown names raise TypeError).

        Returns
        -------
        result
            The new result (also ``self.result``).
        """
        s = self._changed(self.settings, changes)
        res = self.evaluate(s)
        self.settings, self.result = s, res
        self._key = self._draw(s, res)
        if self._image is not None:
            self._image.value = self.png()
            if self._status is not None:
                self._status.value = self.status(res)
        return res

    def render(self):
        """Bring the figure's pixels up to date (blit over the cached background)."""
        canvas = self._canvas
        if self.figure.dpi != self.live_dpi:
            self.figure.set_dpi(self.live_dpi)
            self._bg = self._chrome = None
        if self._bg is None or self._key != self._bg_key:
            if not self._layer:
                canvas.draw()  # animated artists are left out of the background
            else:
                # the chrome alone changes rarely (axis limits): a new layer (e.g. the FLC's
                # surface) is drawn over the cached chrome, without redrawing every tick
                if self._bg is None or self._chrome is None:
                    canvas.draw()
                    self._fixed_boxes = None  # measured again, after this draw
                    self._chrome = canvas.copy_from_bbox(self.figure.bbox)
                    self._chrome_drawn = self._chrome_key
                    layer_done = False
                elif self._chrome_key != self._chrome_drawn:
                    layer_done = self._redraw_chrome_axes()
                else:
                    canvas.restore_region(self._chrome)
                    layer_done = False
                if not layer_done:
                    for a in self._layer:
                        self.figure.draw_artist(a)
            self._bg = canvas.copy_from_bbox(self.figure.bbox)
            self._bg_key = self._key
            self._bg_layer = (list(self._layer), self._layer_key)
        else:
            canvas.restore_region(self._bg)
        for a in self._animated:
            self.figure.draw_artist(a)
        return canvas

    def _redraw_chrome_axes(self):
        """A new chrome key: redraw the chrome of ``self._chrome_axes`` only (or all of it).

        The contract of ``_chrome_axes``: the chrome key describes those axes alone, and
        everything else on the figure is fixed once drawn. The cached chrome is restored,
        the columns of the figure each of those axes owns -- from its window box out to the
        figure's edge or to the nearest other axes' tight box (ticks, labels, colour bar) --
        are painted with the figure's background and the axes are drawn again there: the
        same pixels as a full draw (tests/test_flc_tuner.py compares them), for a third of
        its cost (tick labels are most of a draw). Axes that share columns with another
        get a full draw.
        """
        from matplotlib.transforms import Bbox

        canvas, fig = self._canvas, self.figure
        mine = [ax for ax in self._chrome_axes if ax in fig.axes]
        boxes = [] if mine else None
        renderer = canvas.get_renderer()
        if mine and self._fixed_boxes is None:  # the other axes are fixed: measured once
            self._fixed_boxes = [ax.get_tightbbox(renderer) for ax in fig.axes
                                 if ax not in mine]
        for ax in mine:
            wb = ax.get_window_extent(renderer)
            x0, x1 = 0.0, fig.bbox.x1
            for ob in self._fixed_boxes:
                if ob.x0 >= wb.x1:
                    x1 = min(x1, math.floor(ob.x0))
                elif ob.x1 <= wb.x0:
                    x0 = max(x0, math.ceil(ob.x1))
                else:
                    boxes = None
                    break
            if boxes is None:
                break
            boxes.append(Bbox.from_extents(x0, 0.0, x1, fig.bbox.y1))
        if boxes is None:
            canvas.draw()
            self._fixed_boxes = None
        else:
            canvas.restore_region(self._chrome)
            patch = fig.patch
            for ax, box in zip(mine, boxes, strict=True):
                patch.set_clip_box(box)
                try:
                    patch.draw(renderer)
                finally:
                    patch.set_clip_box(None)
                ax.draw(renderer)  # leaves out its animated artists, as a full draw does
        self._chrome = canvas.copy_from_bbox(fig.bbox)
        self._chrome_drawn = self._chrome_key
        return boxes is not None and self._reuse_layer(boxes, renderer)

    def _reuse_layer(self, boxes, renderer) -> bool:
        """After a partial chrome redraw: put back the old background (chrome and layer)
        outside ``boxes`` instead of drawing the layer again, when the layer is the one in
        it (the same artists and the same ``_layer_key``, which a subclass sets to what its
        layer shows; None: never reused) and lies outside ``boxes`` (each artist's clip box,
        or its extent if unclipped). True if it did."""
        old = getattr(self, "_bg_layer", None)
        if self._bg is None or old is None or self._layer_key is None:
            return False
        artists, key = old
        if (key != self._layer_key or len(artists) != len(self._layer)
                or any(a is not b for a, b in zip(artists, self._layer, strict=True))):
            return False
        for a in self._layer:
            ext = a.get_clip_box() if a.get_clip_on() and a.get_clip_box() is not None \
                else a.get_window_extent(renderer)
            if any(not (ext.x0 >= b.x1 or ext.x1 <= b.x0) for b in boxes):
                return False
        W, H = self.figure.bbox.x1, self.figure.bbox.y1
        edges = sorted((b.x0, b.x1) for b in boxes)
        x = 0.0
        for x0, x1 in [*edges, (W, W)]:  # the columns between the redrawn ones
            if x0 > x:
                # full-height strips, in place (xy: where the saved region's corner goes)
                self._canvas.restore_region(self._bg, bbox=(x, 0, x0, H), xy=(0, 0))
            x = max(x, x1)
        return True

    def png(self) -> bytes:
        """The live picture: the current figure at ``live_dpi`` as PNG bytes (fast path)."""
        return rgb_png(self.render().buffer_rgba())

    def static_png(self, dpi: int | None = None) -> bytes:
        """The current figure as PNG bytes at ``dpi`` (default ``static_dpi``), fully drawn.

        Parameters
        ----------
        dpi : int, optional
            Resolution, dots per inch.
        """
        buf = io.BytesIO()
        self.figure.savefig(buf, format="png", dpi=dpi or self.static_dpi)
        self._bg = self._chrome = None  # savefig re-rendered the canvas at another size
        return buf.getvalue()

    # -- display ---------------------------------------------------------------------
    def snapshot(self):
        """The current figure as an ``IPython.display.Image`` (one PNG; no widgets)."""
        from IPython.display import Image

        return Image(data=self.static_png(), format="png")

    def widgets(self):
        """The live panel: the controls and the figure (an ``ipywidgets.VBox``).

        Every control change calls :meth:`update` (sliders while they are dragged);
        ``self.widgets_by_name`` maps settings fields to their widgets.
        """
        import ipywidgets as W

        ws = {}
        for c in self.controls:
            w = c.widget(getattr(self.settings, c.name))
            w.observe(self._on_change(c), names="value")
            ws[c.name] = w
        self.widgets_by_name = ws
        self._status = W.HTML(self.status(self.result))
        png = self.png()
        w, h = self._canvas.get_width_height()
        # natural size: a stretched PNG is blurred, and an unsized one jumps while loading
        self._image = W.Image(value=png, format="png",
                              layout=W.Layout(width=f"{w}px", height=f"{h}px",
                                              flex="0 0 auto", align_self="flex-start"))
        self._image.add_class("lynxlab-tuner-figure")
        k = self.controls_per_column
        items = list(ws.values())
        cols = [W.VBox(items[i:i + k]) for i in range(0, len(items), k)]
        box = W.VBox([W.HBox(cols), self._status, self._image])
        box.add_class("lynxlab-tuner")
        return box

    def _on_change(self, control: Control):
        """The observer of one control: record the value, then update at once, synchronously.

        Sliders send a value on every step of a drag (``continuous_update=True``). The
        coalescing is shared with ipywidgets: its front end keeps one message in flight
        per widget and merges the values that arrive meanwhile into the next one, sent
        when the kernel is idle again. Running the update inside the handler keeps the
        kernel busy for exactly that long, so a burst of slider events during an update
        becomes one more update with the newest value, not a queue of stale ones
        (deferring the work would acknowledge every event at once and defeat this).
        Values of several controls recorded before an update are applied together.
        """
        def handler(change):
            self.n_events += 1
            self._pending[control.name] = control.to_setting(change["new"])
            if not self._scheduled:  # not re-entered from inside an update
                self._scheduled = True
                try:
                    while self._pending:
                        self._flush()
                finally:
                    self._scheduled = False
        return handler

    def _flush(self):
        """Apply the recorded control values in one :meth:`update` (see :meth:`_on_change`)."""
        changes, self._pending = self._pending, {}
        if not changes:
            return
        self.n_updates += 1
        t0 = time.perf_counter()
        try:
            self.update(**changes)
            self.update_seconds = time.perf_counter() - t0
        except (TypeError, ValueError) as exc:  # the controls allow it, evaluate does not
            if self._status is not None:
                self._status.value = f"<b>not applied:</b> {exc}"

    def static_note(self) -> str:
        """The line shown under the static figure: what the live version does, and how."""
        return (f"<p class='lynxlab-tuner-note'><em>Static picture of the default state.</em> "
                f"Live, {self.live_note}: {HOW_TO_GO_LIVE}.</p>")

    def show(self) -> None:
        """Display the tuner: a PNG and one line under static output, else the live panel."""
        from IPython.display import HTML, display

        if context.static_output():
            display(self.snapshot(), HTML(self.static_note()))
        else:
            display(self.widgets())

    def _ipython_display_(self):
        self.show()

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.settings!r})"
