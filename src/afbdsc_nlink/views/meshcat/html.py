"""The offline view: the scene recorded in memory and written as one self-contained HTML page.

The page inlines meshcat's viewer, the meshes and the animation, fetches nothing and plays
once on load; ``#t=2.5`` in its URL shows it paused at 2.5 s of animation time. A clock in
the top left corner (``<div id="clock">``) shows the simulated time of the frame on screen,
read from meshcat's ``viewer.animator.time`` (animation seconds) at every browser frame.
"""

from __future__ import annotations

import base64
from pathlib import Path
from typing import Any

__all__ = ["SceneRecorder"]


class SceneRecorder:
    """Stands in for meshcat's ``ViewerWindow``: keeps the commands instead of sending them.

    Later ``set_transform``/``set_property`` commands on the same path (and property)
    replace earlier ones in place; everything else is kept in the order it was sent, which
    is the order the page replays it in.
    """

    def __init__(self) -> None:
        self._commands: list[bytes] = []
        self._slots: dict[tuple[str, str, str], int] = {}

    def send(self, command: Any) -> None:
        """Keep a command (meshcat's ``ViewerWindow.send``)."""
        import umsgpack

        data = command.lower()
        packed = umsgpack.packb(data, force_float_precision="single")
        kind = str(data.get("type", ""))
        if kind in ("set_transform", "set_property"):
            key = (kind, str(data.get("path", "")), str(data.get("property", "")))
            if key in self._slots:
                self._commands[self._slots[key]] = packed
                return
            self._slots[key] = len(self._commands)
        self._commands.append(packed)

    def html(
        self, title: str, legend: str, *, start: float = 0.0, speed: float = 1.0, end: float = 0.0
    ) -> str:
        """The page: meshcat's viewer, the recorded commands, the clock and the ``#t=`` seek.

        Parameters
        ----------
        title, legend : str
            The page's title and the one-line legend under the view.
        start : float
            Simulated time [s] of the first frame.
        speed : float
            Playback speed: one animation second is ``speed`` simulated seconds.
        end : float
            Simulated time [s] of the last frame (the clock stops there).
        """
        import meshcat

        js_path = Path(str(meshcat.__file__)).resolve().parent / "viewer" / "dist" / "main.min.js"
        viewer_js = js_path.read_text(encoding="utf-8")
        commands = ",\n".join(f'"{base64.b64encode(c).decode("ascii")}"' for c in self._commands)
        return _PAGE.format(
            title=_html_escape(title),
            legend=_html_escape(legend),
            viewer_js=viewer_js,
            commands=commands,
            start=repr(float(start)),
            speed=repr(float(speed)),
            end=repr(float(max(end, start))),
        )


def _html_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


_PAGE = """<!DOCTYPE html>
<html>
<head>
<meta charset="utf-8">
<title>{title}</title>
<style>
  body {{ margin: 0; }}
  #meshcat-pane {{ width: 100vw; height: 100vh; overflow: hidden; }}
  #legend {{ position: absolute; left: 8px; bottom: 8px; padding: 4px 8px;
            font: 12px sans-serif; color: #222; background: rgba(255, 255, 255, 0.75); }}
  #clock {{ position: absolute; left: 8px; top: 8px; padding: 4px 10px;
           font: bold 16px monospace; color: #222; background: rgba(255, 255, 255, 0.8); }}
</style>
</head>
<body>
<div id="meshcat-pane"></div>
<div id="legend">{legend}</div>
<div id="clock" title="simulated time of the frame on screen">t = {start} s</div>
<script>
{viewer_js}
</script>
<script>
var viewer = new MeshCat.Viewer(document.getElementById("meshcat-pane"));
(function () {{
  var commands = [
{commands}
  ];
  commands.forEach(function (b64, i) {{
    var raw = atob(b64);
    var bytes = new Uint8Array(raw.length);
    for (var k = 0; k < raw.length; k++) {{ bytes[k] = raw.charCodeAt(k); }}
    try {{ viewer.handle_command_bytearray(bytes); }}
    catch (err) {{ console.error("afbdsc-nlink: scene command " + i + " failed", err); }}
  }});
  // "#t=2.5": show the animation paused at 2.5 s instead of playing it.
  var match = /(?:^#|&)t=([-+0-9.eE]+)/.exec(window.location.hash);
  if (match && isFinite(parseFloat(match[1]))) {{
    var t = parseFloat(match[1]);
    viewer.animator.pause();
    viewer.animator.seek(t);
    viewer.animator.display_progress(t);
  }}
}})();
// The clock: simulated time = start + speed * animation time, shown at every frame.
(function () {{
  var start = {start}, speed = {speed}, end = {end};
  var clock = document.getElementById("clock");
  var shown = null;
  function tick() {{
    var a = viewer.animator && isFinite(viewer.animator.time) ? viewer.animator.time : 0;
    var t = Math.min(Math.max(start + speed * a, start), end);
    var text = "t = " + t.toFixed(2) + " s";
    if (text !== shown) {{ clock.textContent = text; shown = text; }}
    window.requestAnimationFrame(tick);
  }}
  tick();
}})();
</script>
</body>
</html>
"""
