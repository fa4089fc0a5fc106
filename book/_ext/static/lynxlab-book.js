/* lynxlab book: figures open full size, nothing wider than the column is cut off
   silently (loaded by book/_ext/lynxlab_book.py; no network, no library).

   - Every figure of a cell output is a button: a click (or Enter) opens it at its
     natural size in an overlay that scrolls; a click, Escape or the button closes it.
   - A display equation a little wider than the column (up to 30 %) is scaled to fit;
     anything still wider than its box (equations, code, tables, outputs) gets a shadow
     at its right edge and a line under it saying that it scrolls sideways.
   - Where a figure uses the right margin, the page's "Contents" box (sticky, in that
     margin) fades out while the figure passes under it, instead of being cut by it.
   - Search results quote the maths of a page as text (K_t -> Kt, \\omega -> ω), not as
     TeX source.
   When done, <html data-lynxlab-cues="done"> (the browser tests wait for it). */
(() => {
  "use strict";
  const FIGURES = ".cell_output img, figure.lynxlab-output-figure img";
  const SCROLLERS = ["main pre", "main div.cell_output .output", "main .cell_output > div",
    "main mjx-container[display='true']", "main .pst-scrollable-table-container",
    "main .table-wrapper", "main div.math"].join(", ");
  const MAX_SCALE_DOWN = 1.3;

  function openFull(img) {
    const box = document.createElement("div");
    box.className = "lynxlab-lightbox";
    box.setAttribute("role", "dialog");
    box.setAttribute("aria-modal", "true");
    box.setAttribute("aria-label", img.alt || "figure, full size");
    const big = document.createElement("img");
    big.src = img.currentSrc || img.src;
    big.alt = img.alt;
    const close = document.createElement("button");
    close.type = "button";
    close.className = "lynxlab-lightbox-close";
    close.textContent = "Close \u2715";
    box.append(big, close);
    const done = () => {
      box.remove();
      document.removeEventListener("keydown", onKey);
      img.focus();
    };
    const onKey = (ev) => { if (ev.key === "Escape") done(); };
    box.addEventListener("click", done);
    document.addEventListener("keydown", onKey);
    document.body.append(box);
    close.focus();
  }

  function wireFigures() {
    document.querySelectorAll(FIGURES).forEach((img) => {
      if (img.dataset.lynxlabZoom || img.closest(".lynxlab-meshcat")) return;
      img.dataset.lynxlabZoom = "1";
      img.tabIndex = 0;
      img.setAttribute("role", "button");
      img.title = "Open the figure full size";
      img.addEventListener("click", () => openFull(img));
      img.addEventListener("keydown", (ev) => {
        if (ev.key === "Enter" || ev.key === " ") { ev.preventDefault(); openFull(img); }
      });
    });
  }

  const overflows = (el) => el.scrollWidth > el.clientWidth + 1;

  function markOverflow() {
    document.querySelectorAll(".lynxlab-scroll-cue").forEach((c) => c.remove());
    document.querySelectorAll(SCROLLERS).forEach((el) => {
      el.classList.remove("lynxlab-scrolls");
      if (el.tagName === "MJX-CONTAINER") {
        // MathJax sizes each container itself (font-size 127.3 % ...): scale from that
        if (!("lynxlabFont" in el.dataset)) el.dataset.lynxlabFont = el.style.fontSize || "";
        el.style.fontSize = el.dataset.lynxlabFont;
        if (overflows(el)) {
          const ratio = el.scrollWidth / el.clientWidth;
          const base = parseFloat(el.dataset.lynxlabFont) || 100;
          if (ratio <= MAX_SCALE_DOWN) el.style.fontSize = `${(base * 0.97 / ratio).toFixed(1)}%`;
        }
      }
      if (!overflows(el) || el.closest(".lynxlab-scrolls") || el.querySelector(".lynxlab-scrolls")) return;
      const style = getComputedStyle(el);
      if (style.overflowX === "visible") return; // its parent scrolls (checked on its own)
      el.classList.add("lynxlab-scrolls");
      el.tabIndex = 0; // keyboard users can scroll it too
      const cue = document.createElement("div");
      cue.className = "lynxlab-scroll-cue";
      cue.setAttribute("aria-hidden", "true");
      cue.textContent = "\u21e2 wider than the column: scroll sideways for the rest";
      // under the equation's block (div.math lays its children out in a row)
      const block = el.tagName === "MJX-CONTAINER" && el.parentElement.matches("div.math, p")
        ? el.parentElement : el;
      block.after(cue);
    });
    document.documentElement.dataset.lynxlabCues = "done";
  }

  // the "Contents" box of the right margin, hidden while a figure overlaps it
  function tocBox() {
    const toc = document.querySelector(".bd-sidebar-secondary");
    if (!toc || !toc.getClientRects().length) return null;
    const inner = toc.querySelector(".sidebar-secondary-items") || toc;
    return {toc: toc, rect: inner.getBoundingClientRect()};
  }
  function figuresOverToc() {
    const box = tocBox();
    if (!box || box.rect.height < 1) return false;
    const r = box.rect;
    return Array.from(document.querySelectorAll(FIGURES)).some((img) => {
      const f = img.getBoundingClientRect();
      return f.width > 0 && f.right > r.left && f.left < r.right && f.bottom > r.top
        && f.top < r.bottom;
    });
  }
  function updateToc() {
    const box = tocBox();
    if (!box) return;
    // measured with the box shown: its own rectangle does not depend on the class
    box.toc.classList.toggle("lynxlab-toc-covered", figuresOverToc());
  }
  window.lynxlabFiguresOverToc = figuresOverToc;

  let timer = null;
  function later() {
    clearTimeout(timer);
    timer = setTimeout(markOverflow, 150);
  }

  const GREEK = {alpha: "α", beta: "β", gamma: "γ", delta: "δ", Delta: "Δ", epsilon: "ε",
    varepsilon: "ε", zeta: "ζ", eta: "η", theta: "θ", vartheta: "θ", Theta: "Θ", kappa: "κ",
    lambda: "λ", mu: "μ", nu: "ν", xi: "ξ", pi: "π", rho: "ρ", sigma: "σ", Sigma: "Σ",
    tau: "τ", phi: "φ", varphi: "φ", Phi: "Φ", omega: "ω", Omega: "Ω", cdot: "·",
    times: "×", pm: "±", infty: "∞", le: "≤", ge: "≥", leq: "≤", geq: "≥", to: "→",
    approx: "≈", ne: "≠", neq: "≠", sum: "Σ", int: "∫", partial: "∂", circ: "°"};
  function texToText(tex) {
    return tex.replace(/^\s*(\\\(|\\\[|\$\$)/, "").replace(/(\\\)|\\\]|\$\$)\s*$/, "")
      .replace(/\\(frac|dfrac|tfrac)\s*\{([^{}]*)\}\s*\{([^{}]*)\}/g, "($2)/($3)")
      .replace(/\\([A-Za-z]+)/g, (m, name) => (name in GREEK ? GREEK[name] : " "))
      .replace(/\\[,;:!]/g, " ").replace(/[{}_^&\\]/g, "").replace(/\s+/g, " ").trim();
  }
  function plainSearchSnippets() {
    if (typeof Search === "undefined" || !Search.htmlToText || Search.lynxlabPlain) return;
    const original = Search.htmlToText;
    Search.htmlToText = (html, anchor) => {
      const doc = new DOMParser().parseFromString(html, "text/html");
      doc.querySelectorAll(".math").forEach((m) => {
        m.textContent = ` ${texToText(m.textContent)} `;
      });
      return original(doc.documentElement.outerHTML, anchor);
    };
    Search.lynxlabPlain = true;
  }
  window.lynxlabTexToText = texToText;
  plainSearchSnippets();

  function start() {
    wireFigures();
    const mj = window.MathJax && window.MathJax.startup && window.MathJax.startup.promise;
    (mj || Promise.resolve()).then(markOverflow, markOverflow);
    window.addEventListener("resize", later);
    updateToc();
    // a few rectangles per event (no animation frame: those do not run in every browser)
    window.addEventListener("scroll", updateToc, {passive: true});
    window.addEventListener("resize", updateToc);
    document.querySelectorAll(FIGURES).forEach((img) => img.addEventListener("load", updateToc));
  }

  if (document.readyState === "complete") start();
  else window.addEventListener("load", start);
})();
