"""Reading a file the user named: only a regular file, and only after its size is known.

A path from a command line or an upload may be a directory, a FIFO (``open`` would wait for
a writer for ever), a device (``/dev/zero`` never ends) or a file far larger than any font
or glyph. ``regular_file`` checks with ``os.stat`` — which neither opens nor blocks — and
raises ``GlyphError("unreadable", …)`` naming the path and the problem; ``read_bytes`` then
reads at most the limit.
"""
from __future__ import annotations

import os
import stat

from model.outline.glyph import GlyphError

MAX_FONT_BYTES = 64 * 1024 * 1024  # the largest corpus files (CJK collections) are ~30 MB


def beginning(head: bytes, n: int = 12) -> str:
    """How a file begins, in words a person reads: its first characters where they are plain
    text ("it begins with the text “this is a”"), else its first bytes in hex."""
    head = bytes(head[:n])
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        text = None
    if text is not None and text.strip() and all(c.isprintable() or c in " \t" for c in text.replace("\n", " ")):
        return f"it begins with the text “{' '.join(text.split())}”"
    return "it begins with the bytes " + " ".join(f"{b:02x}" for b in head[:8])


def _size(n: int) -> str:
    return f"{n / 1e6:.1f} MB" if n >= 1e6 else f"{n / 1e3:.0f} kB"


def regular_file(path: str, what: str = "file", max_bytes: int | None = None) -> int:
    """The size of ``path`` if it is a regular file within ``max_bytes``; GlyphError otherwise."""
    if not path:
        raise GlyphError("unreadable", f"{what}: no file given")
    try:
        st = os.stat(path)
    except FileNotFoundError:
        raise GlyphError("unreadable", f"{what} {path}: no such file") from None
    except OSError as e:
        raise GlyphError("unreadable", f"{what} {path}: cannot be read ({e.strerror})") from None
    if stat.S_ISDIR(st.st_mode):
        raise GlyphError("unreadable", f"{what} {path}: not a regular file (a folder)")
    if not stat.S_ISREG(st.st_mode):
        raise GlyphError("unreadable", f"{what} {path}: not a regular file (a device, pipe or socket)")
    if max_bytes is not None and st.st_size > max_bytes:
        raise GlyphError("unreadable", f"{what} {path}: too large ({_size(st.st_size)}; at most {_size(max_bytes)})")
    return st.st_size


def read_bytes(path: str, what: str = "file", max_bytes: int = MAX_FONT_BYTES) -> bytes:
    """The contents of a regular file of at most ``max_bytes``."""
    regular_file(path, what, max_bytes)
    try:
        with open(path, "rb") as f:
            data = f.read(max_bytes + 1)
    except OSError as e:
        raise GlyphError("unreadable", f"{what} {path}: cannot be read ({e.strerror})") from None
    if len(data) > max_bytes:  # it grew since the check
        raise GlyphError("unreadable", f"{what} {path}: too large (at most {_size(max_bytes)})")
    return data
