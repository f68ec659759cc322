"""The characters the project draws: which ones, in which order, and what each is called.

A character set is configuration: a dataset records the one it was built with
(``index.json`` "chars"), and everything downstream takes its set from there or from a
checkpoint, never from a constant of its own. The order is fixed and always starts with
the 52 letters, so a set's first 52 slots are the letters of every earlier dataset and
checkpoint.

    LETTERS      A–Z a–z (52): every font of the corpus has all of them
    DIGITS       0–9
    PUNCTUATION  . , : ; ! ? ' " - ( ) & /
    FULL         LETTERS + DIGITS + PUNCTUATION (75): glyphs beyond the letters may be
                 missing from a font; a dataset then masks them (``present``)
    DRAWN        the characters of Google Fonts' GF Latin Core (``LATIN_CORE``, as the
                 ``glyphsets`` package defines it) that a designer draws rather than
                 composes: FULL, then the others in code point order — the ASCII symbols,
                 Latin-1's signs, Æ Ø ß Ł …, the dashes and quotes, and the spacing accents
                 (` ´ ˆ ˜ ¯ ˘ ˙ ¨ ˚ ˝ ˇ ¸ ˛). Not in it: the space and no-break space (blank),
                 the accented letters (``unicodedata`` decomposes them: base + mark) and the
                 combining marks (zero-width copies of the spacing accents, ``COMBINING``)

Glyph names are the Adobe Glyph List's (``zero``, ``period``, ``quotedbl`` …); letters are
their own names. SVG file names follow the UFO convention (``A_.svg`` for A, ``a.svg`` for
a, the glyph name for the rest), so no two collide on a case-insensitive file system.
"""
from __future__ import annotations

import functools
import importlib.util
import os
import unicodedata

from fontTools.agl import UV2AGL
from fontTools.ufoLib.filenames import userNameToFileName

LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
DIGITS = "0123456789"
PUNCTUATION = ".,:;!?'\"-()&/"
FULL = LETTERS + DIGITS + PUNCTUATION
GROUPS = (("letters", LETTERS), ("digits", DIGITS), ("punctuation", PUNCTUATION))
BLANK = "\u0020\u00a0"  # the space and the no-break space: advances, no outline
# combining mark → the spacing accent it is drawn from (the comma below from the comma itself)
COMBINING = {"\u0300": "`", "\u0301": "\u00b4", "\u0302": "\u02c6", "\u0303": "\u02dc", "\u0304": "\u00af",
             "\u0306": "\u02d8", "\u0307": "\u02d9", "\u0308": "\u00a8", "\u030a": "\u02da", "\u030b": "\u02dd",
             "\u030c": "\u02c7", "\u0326": ",", "\u0327": "\u00b8", "\u0328": "\u02db"}


def _nam_file(glyphset: str) -> str:
    """The ``glyphsets`` package's code point list of a glyph set (found without importing the
    package, whose import loads its whole language database)."""
    spec = importlib.util.find_spec("glyphsets")
    if spec is None or not spec.submodule_search_locations:
        raise ImportError("the glyphsets package is not installed (pip install -r requirements.txt)")
    return os.path.join(list(spec.submodule_search_locations)[0], "results", "nam", f"{glyphset}.nam")


@functools.lru_cache(maxsize=None)
def glyph_set(glyphset: str = "GF_Latin_Core") -> str:
    """The characters of a Google Fonts glyph set, in code point order."""
    with open(_nam_file(glyphset), encoding="utf-8") as f:
        points = [int(line.split()[0], 16) for line in f if line.startswith("0x")]
    return "".join(chr(p) for p in sorted(set(points)) if p)


def is_composite(char: str) -> bool:
    """A character Unicode decomposes canonically (é = e + ◌́): a font composes it."""
    d = unicodedata.decomposition(char)
    return bool(d) and not d.startswith("<")


def _drawn() -> str:
    extra = [c for c in glyph_set() if c not in FULL and c not in BLANK and c not in COMBINING
             and not is_composite(c)]
    return FULL + "".join(extra)


LATIN_CORE = glyph_set()
DRAWN = _drawn()


def glyph_name(char: str) -> str:
    """The AGL name of a character (letters are their own names; ``uniXXXX`` where the AGL
    has none)."""
    if char in LETTERS:
        return char
    return UV2AGL.get(ord(char)) or f"uni{ord(char):04X}"


def svg_filename(char: str) -> str:
    """UFO-style file name of the glyph name: ``A_.svg`` for A, ``a.svg`` for a, ``zero.svg``
    for 0, ``A_E_.svg`` for Æ (an underscore after each capital, so that no two names collide
    on a case-insensitive file system)."""
    return userNameToFileName(glyph_name(char), suffix=".svg")


@functools.lru_cache(maxsize=None)
def _by_name() -> dict:
    out = {}
    for c in DRAWN:
        out[glyph_name(c)] = c
        out[svg_filename(c)[:-len(".svg")]] = c
    return out


def char_of_name(name: str) -> str | None:
    """The drawn character a glyph name or file stem names (``A_``, ``a``, ``zero``,
    ``quotedbl``, ``A_E_``), or None."""
    if len(name) == 1 and name in DRAWN:
        return name
    return _by_name().get(name)


def group_of(char: str) -> str:
    """'letters', 'digits', 'punctuation', or for the rest of ``DRAWN`` 'marks' (the spacing
    accents) and 'symbols'."""
    for group, members in GROUPS:
        if char in members:
            return group
    if char in COMBINING.values() and char != ",":
        return "marks"
    if char in DRAWN:
        return "symbols"
    raise ValueError(f"{char!r} is not in the character set")


def check_charset(chars: str) -> str:
    """``chars`` if it is a usable set: the 52 letters first, then characters of ``DRAWN``,
    each once; ValueError naming the problem otherwise."""
    if not chars.startswith(LETTERS):
        raise ValueError("a character set starts with the 52 letters A–Z a–z")
    extra = chars[len(LETTERS):]
    bad = [c for c in extra if c not in DRAWN[len(LETTERS):]]
    if bad:
        raise ValueError(f"not in the character set: {' '.join(bad)}")
    if len(set(chars)) != len(chars):
        raise ValueError("a character is listed twice")
    return chars
