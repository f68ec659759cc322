"""Sessions end when they have been idle for the session TTL (``python -m app --session-ttl``).

Gradio keeps, per session, the ``gr.State`` dict (with its font: tens of MB of images and
candidates) and its own copy of the page's configuration, updated with every value shown
(the glyph grid's HTML, the A/B lists): ~3 MB even for a session that never generated.
``gr.State(time_to_live=…)`` alone frees only the dict, and counts from its last write, so
a visitor who only types in the tester would lose the font while still at work. Here a
task on the server's event loop (started by the app's lifespan) drops every session whose
last request is older than the TTL, counting a request waiting in the queue or running as
use (a visitor queued behind others, or waiting for a long refinement, is not idle):
Gradio's ``delete_state`` runs the state's ``delete_callback`` (``Expiry.ended``: the
session's download folder goes), then the session's entry leaves Gradio's store, and the
freed memory is handed back to the system.
"""
from __future__ import annotations

import asyncio
import contextlib
import ctypes
import datetime
import gc
import logging
import threading

DEFAULT_TTL_S = 3600.0
MIN_TTL_S = 2.0

log = logging.getLogger(__name__)


def busy_sessions(app) -> set:
    """The sessions with a request waiting in Gradio's queue or running (read from the
    queue's own lists; nothing, should a Gradio release name them otherwise)."""
    try:
        queue = app.get_blocks()._queue
        waiting = [e for q in list(queue.event_queue_per_concurrency_id.values()) for e in list(q.queue)]
        running = [e for job in list(queue.active_jobs) if job for e in job]
        return {e.session_hash for e in waiting + running if getattr(e, "session_hash", None)}
    except AttributeError:
        return set()


def _trim():
    """Return freed heap pages to the system (glibc; elsewhere nothing to do)."""
    try:
        ctypes.CDLL("libc.so.6").malloc_trim(0)
    except (OSError, AttributeError):
        pass


class Expiry:
    """The session TTL of one app: the state's delete callback and the sweeping task."""

    def __init__(self, ttl_s: float, downloads):
        if not ttl_s >= MIN_TTL_S:
            raise ValueError(f"the session TTL must be at least {MIN_TTL_S:g} s, not {ttl_s}")
        self.ttl_s = float(ttl_s)
        self.every_s = max(1.0, min(30.0, self.ttl_s / 4))
        self.downloads = downloads
        self.ended_count = 0  # sessions whose state has been deleted
        self._lock = threading.Lock()

    def ended(self, value):
        """``gr.State``'s delete_callback: the session's files go with it. Never raises
        (Gradio's own sweeper would stop at an exception)."""
        try:
            if isinstance(value, dict) and value.get("id"):
                self.downloads.remove(value["id"])
            with self._lock:
                self.ended_count += 1
        except Exception:  # noqa: BLE001
            log.exception("could not remove an ended session's files")

    def sweep(self, holder, busy=(), now: datetime.datetime | None = None) -> int:
        """End every session of Gradio's ``StateHolder`` idle for longer than the TTL (and not
        ``busy``); → how many."""
        now = now or datetime.datetime.now()
        for sid in busy:
            if sid in holder.time_last_used:
                holder.time_last_used[sid] = now  # in use: idle from the end of its request on
        idle = [sid for sid, last in list(holder.time_last_used.items())
                if (now - last).total_seconds() > self.ttl_s and sid not in busy]
        for sid in idle:
            holder.delete_state(sid)  # calls ended() for the session's state
            holder.session_data.pop(sid, None)
            holder.time_last_used.pop(sid, None)
        live = {v["id"] for data in list(holder.session_data.values())
                for v in list(getattr(data, "state_data", {}).values()) if isinstance(v, dict) and v.get("id")}
        self.downloads.prune(self.ttl_s, live=live)  # files whose session ended without a callback
        if idle:
            gc.collect()
            _trim()
        return len(idle)

    async def _run(self, app):
        while True:
            await asyncio.sleep(self.every_s)
            try:
                self.sweep(app.state_holder, busy_sessions(app))
            except Exception:  # noqa: BLE001 — the next round tries again
                log.exception("session sweep failed")

    @contextlib.asynccontextmanager
    async def lifespan(self, app):
        """For ``launch(app_kwargs={"lifespan": …})``: sweeps while the server runs."""
        task = asyncio.create_task(self._run(app))
        try:
            yield
        finally:
            task.cancel()
            with contextlib.suppress(asyncio.CancelledError):
                await task
