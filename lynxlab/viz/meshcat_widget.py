"""A Jupyter widget that runs meshcat's viewer in the notebook page: live with no port.

In Binder, JupyterHub, VS Code or Colab the student's browser cannot reach a port
of the kernel's machine, so meshcat's server (an iframe to ``127.0.0.1:7000``) shows
nothing there. This widget (anywidget) instead carries the very same msgpack command
buffers over the kernel's own widget comm, which every Jupyter frontend already
tunnels, and feeds them to meshcat's bundled viewer (``handle_command_bytearray``).

Protocol (custom comm messages): a view asks ``{"type": "lib"}`` once per browser
page when ``window.MeshCat`` is missing and gets the viewer bundle as one binary
buffer; every view says ``{"type": "hello", "view": id}`` and gets the whole current
scene addressed to it; later updates go to all views as ``{"type": "cmds", "seq",
"t"}`` plus buffers. ``t`` is the kernel's wall clock in ms when it sent the update
(the browser tests use it to time set_pose -> picture).
"""

from __future__ import annotations

import time

import anywidget
import traitlets

from .static_embed import MOUNT_JS, viewer_js

__all__ = ["MeshcatWidget"]

_ESM = MOUNT_JS + r"""
function loadLib(model) {
  if (window.MeshCat) { return Promise.resolve(); }
  if (!window.__lynxlabMeshcatLib) {
    window.__lynxlabMeshcatLib = new Promise(function (resolve, reject) {
      var onMsg = function (msg, buffers) {
        if (!msg || msg.type !== "lib") { return; }
        model.off("msg:custom", onMsg);
        var src = new TextDecoder().decode(window.lynxlabMeshcat.u8(buffers[0]));
        var s = document.createElement("script");
        s.src = URL.createObjectURL(new Blob([src], {type: "text/javascript"}));
        s.onload = function () { resolve(); };
        s.onerror = function () { reject(new Error("lynxlab: meshcat viewer failed to load")); };
        document.head.appendChild(s);
      };
      model.on("msg:custom", onMsg);
      model.send({type: "lib"});
    });
  }
  return window.__lynxlabMeshcatLib;
}

export default {
  async render({ model, el }) {
    var box = document.createElement("div");
    box.className = "lynxlab-meshcat lynxlab-meshcat-live";
    box.style.cssText = "position:relative;width:100%;height:" + model.get("height") +
      "px;overflow:hidden;border:1px solid #d0d4da;border-radius:4px;";
    el.appendChild(box);
    await loadLib(model);
    var opts = {gui: model.get("gui")};
    var viewer = window.lynxlabMeshcat.mount(box, opts);
    var view = Math.random().toString(36).slice(2);
    var onMsg = function (msg, buffers) {
      if (!msg || msg.type !== "cmds") { return; }
      if (msg.to !== undefined && msg.to !== null && msg.to !== view) { return; }
      window.lynxlabMeshcat.apply(box, viewer, buffers, opts, msg.seq);
      if (msg.t) { box.setAttribute("data-lynxlab-sent-at", String(msg.t)); }
    };
    model.on("msg:custom", onMsg);
    model.send({type: "hello", view: view});
    return function () {
      model.off("msg:custom", onMsg);
      try { viewer.renderer.dispose(); viewer.renderer.forceContextLoss(); } catch (e) { }
    };
  }
};
"""


class MeshcatWidget(anywidget.AnyWidget):
    """meshcat's viewer as a widget; ``source()`` returns the scene's command buffers."""

    _esm = _ESM
    height = traitlets.Int(420).tag(sync=True)
    gui = traitlets.Unicode("closed").tag(sync=True)

    def __init__(self, source, **kwargs):
        super().__init__(**kwargs)
        self._source = source
        self.seq = 0
        self.on_msg(self._handle)

    def _handle(self, _widget, content, buffers):
        kind = content.get("type") if isinstance(content, dict) else None
        if kind == "lib":
            self.send({"type": "lib"}, [viewer_js().encode("utf-8")])
        elif kind == "hello":
            self.send({"type": "cmds", "to": str(content.get("view")), "seq": self.seq,
                       "t": time.time() * 1000.0}, list(self._source()))

    def push(self, buffers) -> None:
        """Send command buffers to every view of this widget."""
        buffers = list(buffers)
        if not buffers:
            return
        self.seq += 1
        self.send({"type": "cmds", "seq": self.seq, "t": time.time() * 1000.0}, buffers)
