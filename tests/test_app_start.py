"""The studio's start survives a busy machine: Gradio's own reachability check gives up at one
3 s timeout (and the start failed with "When localhost is not accessible…"); ``app.__main__``
skips it and waits for its page with its own, longer check (``serving``), on a real server
that answers late."""
from __future__ import annotations

import threading
import time
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

from gradio import networking

from app.__main__ import serving
from app.chromium import free_port


class _Late(BaseHTTPRequestHandler):
    def do_HEAD(self):  # noqa: N802 — http.server's name
        time.sleep(4.0)  # longer than Gradio's 3 s
        self.send_response(200)
        self.end_headers()

    def log_message(self, *args):
        pass


def test_a_server_that_answers_late_is_serving():
    srv = ThreadingHTTPServer(("127.0.0.1", 0), _Late)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{srv.server_address[1]}/"
    try:
        assert not networking.url_ok(url)  # Gradio's check would have refused to start
        assert serving(url, within_s=20)
    finally:
        srv.shutdown()
        srv.server_close()


def test_nothing_listening_is_not_serving_after_the_wait():
    t0 = time.monotonic()
    assert not serving(f"http://127.0.0.1:{free_port()}/", within_s=1.0, timeout_s=0.5)
    assert time.monotonic() - t0 < 5
