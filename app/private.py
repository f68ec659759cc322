"""Private downloads and inputs (issue 31, item 7): a session's files are served to the
browser (or API client) that made them, and to nobody else.

Every client gets an owner cookie (``dvf_owner``, random, HttpOnly, SameSite=Strict) on its
first request — the page for a browser, ``/config`` for ``gradio_client``, which sends back
the cookies of that reply — and every later request carries it. ``Ledger`` notes:
- the files a generation wrote, by the name of the folder Gradio copies each into (Gradio's
  own content hash, ``processing_utils.hash_file``, taken in this process with Gradio's
  seed): a ``/gradio_api/file=`` request for such a copy with another owner's cookie, or none,
  is refused (403);
- the files each owner uploaded (``/gradio_api/upload``'s reply): an input file is taken only
  from the owner who uploaded it — a path in Gradio's cache that another session uploaded,
  or a generated file, is refused as an input.
The app's own folder of downloads (``app.downloads``) is never served directly, and a refused
file request's reply names no server path. ``Private`` is the ASGI middleware; it goes into
Gradio's FastAPI app through ``launch(app_kwargs={"middleware": [...]})``.
"""
from __future__ import annotations

import http.cookies
import json
import os
import re
import secrets
import threading
import time

from gradio import processing_utils
from starlette.middleware import Middleware

COOKIE = "dvf_owner"
_TOKEN = re.compile(r"[0-9a-f]{32}")
FILE_ROUTE = "/gradio_api/file="
UPLOAD_ROUTE = "/gradio_api/upload"
REFUSED = b'{"detail": "this file is not available to this session"}'
MAX_UPLOAD_REPLY = 1 << 20  # the JSON list of uploaded paths read from /upload's reply, at most


def owner(request) -> str | None:
    """The owner token of a Gradio ``gr.Request`` (None: not called through the server)."""
    if request is None:
        return None
    token = (getattr(request, "cookies", None) or {}).get(COOKIE)
    return token if isinstance(token, str) and _TOKEN.fullmatch(token) else ""


class Ledger:
    """Who owns which generated file and which upload (``_prune``: for how long)."""

    def __init__(self, work_dir: str, max_age_s: float = 3600.0):
        self.work = os.path.realpath(work_dir)
        self.max_age_s = max_age_s
        self._outputs: dict = {}  # Gradio's cache folder name → (owner, time)
        self._uploads: dict = {}  # real path → (owner, time)
        self._lock = threading.Lock()

    def made(self, paths, who: str | None):
        """``paths`` were written for ``who`` (None: a direct call, nothing to guard)."""
        if who is None:
            return
        now = time.time()
        hashes = [processing_utils.hash_file(p) for p in paths]
        with self._lock:
            for h in hashes:
                self._outputs[h] = (who, now)
            self._prune(now)

    def uploaded(self, paths, who: str):
        now = time.time()
        with self._lock:
            for p in paths:
                if isinstance(p, str):
                    self._uploads[os.path.realpath(p)] = (who, now)
            self._prune(now)

    def may_fetch(self, path: str, who: str | None) -> bool:
        """Whether ``who`` may fetch the served file ``path``: never the app's own folder; a
        copy of a generated file, or an upload, only by its owner; anything else as Gradio decides."""
        real = os.path.realpath(path)
        if real == self.work or real.startswith(self.work + os.sep):
            return False
        with self._lock:
            recs = [self._outputs.get(os.path.basename(os.path.dirname(real))), self._uploads.get(real)]
        return all(rec is None or rec[0] == who for rec in recs)

    def may_use(self, path: str, who: str | None) -> bool:
        """Whether ``who`` may give the file at ``path`` as an input: one it uploaded itself
        (None: a direct call, not through the server)."""
        if who is None:
            return True
        with self._lock:
            rec = self._uploads.get(os.path.realpath(path))
        return rec is not None and rec[0] == who

    def _prune(self, now: float):
        """Forget old entries: uploads after ``max_age_s`` (the session TTL), generated files
        after twice that — Gradio deletes its copies within 1.5 TTL (``delete_cache``), so no
        copy outlives its owner's entry."""
        for d, age in ((self._outputs, 2 * self.max_age_s), (self._uploads, self.max_age_s)):
            for k in [k for k, (_, t) in d.items() if now - t > age]:
                del d[k]


def _cookie(scope) -> tuple:
    """(the owner token of a request, its cookie header's value) — ("", value) where it has none."""
    raw = b"; ".join(v for k, v in scope.get("headers", []) if k == b"cookie").decode("latin-1")
    jar = http.cookies.SimpleCookie()
    try:
        jar.load(raw)
    except http.cookies.CookieError:
        return "", raw
    token = jar[COOKIE].value if COOKIE in jar else ""
    return (token if _TOKEN.fullmatch(token) else ""), raw


class Private:
    """ASGI middleware: the owner cookie on every HTTP request, the ledger's checks on file
    requests, the uploads noted."""

    def __init__(self, app, ledger: Ledger):
        self.app, self.ledger = app, ledger

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        token, raw = _cookie(scope)
        fresh = not token
        if fresh:  # the request goes on as if it had carried its new cookie
            token = secrets.token_hex(16)
            headers = [(k, v) for k, v in scope["headers"] if k != b"cookie"]
            headers.append((b"cookie", (f"{raw}; " if raw else "").encode("latin-1") + f"{COOKIE}={token}".encode()))
            scope = dict(scope, headers=headers)
        path = scope.get("path", "")
        set_cookie = (b"set-cookie", f"{COOKIE}={token}; Path=/; HttpOnly; SameSite=Strict".encode())
        if FILE_ROUTE in path and not self.ledger.may_fetch(path.split(FILE_ROUTE, 1)[1], token):
            await _refuse(send, [set_cookie] if fresh else [])
            return
        await self.app(scope, receive, self._sender(send, path, token, set_cookie if fresh else None,
                                                    scope.get("method") == "POST" and path.endswith(UPLOAD_ROUTE)))

    def _sender(self, send, path: str, token: str, set_cookie, upload: bool):
        """``send`` with the cookie set, a failed file request's reply without its paths, and
        an upload's reply noted in the ledger."""
        state = {"status": 200, "swallow": False, "body": b""}
        quiet = FILE_ROUTE in path or upload

        async def wrapped(message):
            if message["type"] == "http.response.start":
                state["status"] = message["status"]
                headers = list(message.get("headers", []))
                if set_cookie is not None:
                    headers.append(set_cookie)
                if quiet and state["status"] >= 400:  # Gradio's refusals name the server's paths
                    state["swallow"] = True
                    headers = [(k, v) for k, v in headers if k not in (b"content-length", b"content-type")]
                    headers += [(b"content-type", b"application/json"),
                                (b"content-length", str(len(REFUSED)).encode())]
                message = dict(message, headers=headers)
            elif message["type"] == "http.response.body":
                if state["swallow"]:
                    if not message.get("more_body"):
                        await send({"type": "http.response.body", "body": REFUSED})
                    return
                if upload and state["status"] == 200 and len(state["body"]) < MAX_UPLOAD_REPLY:
                    state["body"] += message.get("body", b"")
                    if not message.get("more_body"):
                        self._note_upload(state["body"], token)
            await send(message)

        return wrapped

    def _note_upload(self, body: bytes, token: str):
        try:
            paths = json.loads(body)
        except ValueError:
            return
        if isinstance(paths, list):
            self.ledger.uploaded([p for p in paths if isinstance(p, str)], token)


async def _refuse(send, headers):
    await send({"type": "http.response.start", "status": 403,
                "headers": [(b"content-type", b"application/json"), (b"content-length", str(len(REFUSED)).encode())]
                + headers})
    await send({"type": "http.response.body", "body": REFUSED})


def middleware(ledger: Ledger) -> Middleware:
    return Middleware(Private, ledger=ledger)
