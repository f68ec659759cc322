"""The generation lane as each session sees it: one font at a time per session, its place in
the line and an estimate of the wait.

Gradio's queue runs one generation at a time for the whole app (the "generate" concurrency
group); this keeps its own account of who is waiting so that the page can refuse a second font
from a session that already has one in the line and tell the person how many fonts are ahead of
theirs and about how long that is (the mean of the last generations' times).

``admit`` is called when the person clicks (outside the queue, so it answers at once); the
generation calls ``begin`` when it starts to run and ``finish`` when it ends, whatever the
outcome. A session whose turn never comes (its page closed before it ran) is forgotten after
``stale_s``.
"""
from __future__ import annotations

import threading
import time
from collections import deque


class Busy(ValueError):
    """The session already has a font in the line."""


class Lane:
    def __init__(self, stale_s: float = 1800.0, remember: int = 12):
        self.stale_s = stale_s
        self._lock = threading.Lock()
        self._line: dict[str, float] = {}  # session id → when it was admitted, oldest first
        self._running: dict[str, float] = {}  # session id → when its generation began
        self._times: deque = deque(maxlen=remember)  # seconds of the last generations

    def _drop_stale(self, now: float) -> None:
        for sid in [s for s, t in self._line.items() if now - t > self.stale_s]:
            del self._line[sid]

    def admit(self, sid: str, now: float | None = None) -> tuple[int, float | None]:
        """Put session ``sid``'s next font in the line → (fonts ahead of it, estimated seconds
        until it is done, None before any font was timed). ``Busy`` where it already has one."""
        now = time.monotonic() if now is None else now
        with self._lock:
            self._drop_stale(now)
            if sid in self._line or sid in self._running:
                since = now - self._line.get(sid, self._running.get(sid, now))
                raise Busy(f"a font of this session is already {'being made' if sid in self._running else 'waiting'}"
                           f" (for {since:.0f} s): wait for it to finish, then ask for the next one")
            ahead = len(self._line) + len(self._running)
            self._line[sid] = now
            return ahead, self._estimate(ahead + 1)

    def _estimate(self, fonts: int) -> float | None:
        return fonts * sum(self._times) / len(self._times) if self._times else None

    def begin(self, sid: str, now: float | None = None) -> None:
        with self._lock:
            self._line.pop(sid, None)
            self._running[sid] = time.monotonic() if now is None else now

    def finish(self, sid: str, seconds: float | None = None) -> None:
        """The generation of ``sid`` ended; ``seconds``: how long a whole font took (None: it
        failed or was refused, and tells nothing of the next one's time)."""
        with self._lock:
            self._line.pop(sid, None)
            self._running.pop(sid, None)
            if seconds is not None:
                self._times.append(float(seconds))

    def waiting(self) -> int:
        with self._lock:
            return len(self._line) + len(self._running)


def queued_words(ahead: int, estimate: float | None) -> str:
    """What the page says on admission."""
    where = "Your font is being made now" if ahead == 0 else \
        f"{ahead} font{'s' if ahead > 1 else ''} of other sessions ahead of yours"
    when = f" (about {estimate:.0f} s until it is done)" if estimate is not None else ""
    return f"{where}{when}."
