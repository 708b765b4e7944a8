"""The live preview page of `enigma-pack watch --serve`: the latest preview and diagnostics on a
loopback web page that refreshes itself on every rebuild.

:class:`LivePreview` holds what the page shows — the result line of the last rebuild, its
diagnostics, the last preview that rendered — and serves it from a small threaded HTTP server bound
to 127.0.0.1 only (a pack's diagnostics are nobody else's business):

* ``/`` — the page: a status bar (green after a good rebuild, red after a failed one, which keeps
  the last good preview on show), the preview, the diagnostics;
* ``/preview.png`` — the preview itself;
* ``/version`` — a counter that changes on every update; the page polls it twice a second and
  reloads when it moves.

Nothing here builds or renders: the watch loop calls :meth:`LivePreview.update`.
"""

from __future__ import annotations

import html
import threading
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

__all__ = ["LivePreview"]

_PAGE = """<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>enigma-pack watch — {title}</title>
<style>
body{{font:14px system-ui,sans-serif;margin:0;background:#1e1e1e;color:#ddd}}
.bar{{padding:10px 16px;font-weight:600}} .ok{{background:#1f6f3b;color:#fff}} .bad{{background:#9b1c1c;color:#fff}}
.wait{{background:#555;color:#fff}}
main{{padding:16px}} img{{max-width:100%;image-rendering:pixelated;border:1px solid #444;min-width:480px}}
pre{{background:#111;padding:10px;white-space:pre-wrap;color:#f0c0c0}} .none{{color:#888}}
</style></head><body>
<div class="bar {state}">{line}</div>
<main>{image}{diags}</main>
<script>
const seen = {version};
setInterval(async () => {{
  try {{
    const r = await fetch("/version", {{cache: "no-store"}});
    if (Number(await r.text()) !== seen) location.reload();
  }} catch (e) {{}}
}}, 500);
</script></body></html>
"""


class LivePreview:
    """The page's state and its server (see the module docstring).

    Attributes:
        title: Shown in the page's title (the pack).
        version: Bumped by every :meth:`update`.
        url: ``http://127.0.0.1:PORT/`` once :meth:`start` ran.
    """

    def __init__(self, title: str = "") -> None:
        self.title = title
        self.version = 0
        self.url: str | None = None
        self._lock = threading.Lock()
        self._ok: bool | None = None
        self._line = "waiting for the first build…"
        self._diagnostics: list[str] = []
        self._png: bytes | None = None
        self._server: ThreadingHTTPServer | None = None

    def update(self, ok: bool, line: str, diagnostics: list[str], png: bytes | None = None) -> None:
        """Show a rebuild: its result line and diagnostics; a new preview when ``png`` is given (a
        failed rebuild leaves the last good one on show)."""
        with self._lock:
            self._ok, self._line, self._diagnostics = ok, line, list(diagnostics)
            if png is not None:
                self._png = png
            self.version += 1

    def page(self) -> str:
        with self._lock:
            state = "wait" if self._ok is None else ("ok" if self._ok else "bad")
            image = (f'<img src="/preview.png?v={self.version}" alt="preview">' if self._png is not None
                     else '<p class="none">no preview yet</p>')
            diags = ("<pre>" + html.escape("\n".join(self._diagnostics)) + "</pre>") if self._diagnostics else ""
            return _PAGE.format(title=html.escape(self.title), state=state, line=html.escape(self._line),
                                image=image, diags=diags, version=self.version)

    def start(self, port: int = 0) -> str:
        """Serve on 127.0.0.1:``port`` (0: a free one) in a daemon thread; returns the URL."""
        preview = self

        class Handler(BaseHTTPRequestHandler):
            def do_GET(self):  # the http.server protocol names it
                path = self.path.split("?", 1)[0]
                if path == "/":
                    body, kind = preview.page().encode("utf-8"), "text/html; charset=utf-8"
                elif path == "/version":
                    body, kind = str(preview.version).encode(), "text/plain"
                elif path == "/preview.png" and preview._png is not None:
                    body, kind = preview._png, "image/png"
                else:
                    self.send_error(404)
                    return
                self.send_response(200)
                self.send_header("Content-Type", kind)
                self.send_header("Content-Length", str(len(body)))
                self.send_header("Cache-Control", "no-store")
                self.end_headers()
                self.wfile.write(body)

            def log_message(self, *args):  # the watch prints its own lines
                pass

        self._server = ThreadingHTTPServer(("127.0.0.1", port), Handler)
        self._server.daemon_threads = True
        threading.Thread(target=self._server.serve_forever, name="enigma-watch-serve", daemon=True).start()
        self.url = f"http://127.0.0.1:{self._server.server_address[1]}/"
        return self.url

    def stop(self) -> None:
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None
