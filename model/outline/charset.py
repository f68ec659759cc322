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

Glyph names are the Adobe Glyph List's (``zero``, ``period``, ``quotedbl`` …); letters are
their own names. SVG file names follow the UFO convention (``A_.svg`` for A, ``a.svg`` for
a, the glyph name for the rest), so no two collide on a case-insensitive file system.
"""
from __future__ import annotations

from fontTools.agl import UV2AGL

LETTERS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
DIGITS = "0123456789"
PUNCTUATION = ".,:;!?'\"-()&/"
FULL = LETTERS + DIGITS + PUNCTUATION
GROUPS = (("letters", LETTERS), ("digits", DIGITS), ("punctuation", PUNCTUATION))


def glyph_name(char: str) -> str:
    """The AGL name of a character of the set (letters are their own names)."""
    if char in LETTERS:
        return char
    return UV2AGL[ord(char)]


def svg_filename(char: str) -> str:
    """UFO-style file name: ``A_.svg`` for A, ``a.svg`` for a, ``zero.svg`` for 0."""
    if char in LETTERS:
        return f"{char}_.svg" if char.isupper() else f"{char}.svg"
    return f"{glyph_name(char)}.svg"


def char_of_name(name: str) -> str | None:
    """The character of the set a glyph or file stem names (``A_``, ``a``, ``zero``,
    ``quotedbl``), or None."""
    if len(name) == 2 and name.endswith("_") and name[0] in LETTERS and name[0].isupper():
        return name[0]
    if len(name) == 1 and name in FULL:
        return name
    for c in DIGITS + PUNCTUATION:
        if glyph_name(c) == name:
            return c
    return None


def group_of(char: str) -> str:
    """'letters', 'digits' or 'punctuation'."""
    for group, members in GROUPS:
        if char in members:
            return group
    raise ValueError(f"{char!r} is not in the character set")


def check_charset(chars: str) -> str:
    """``chars`` if it is a usable set: the 52 letters first, then characters of FULL, each
    once; ValueError naming the problem otherwise."""
    if not chars.startswith(LETTERS):
        raise ValueError("a character set starts with the 52 letters A–Z a–z")
    extra = chars[len(LETTERS):]
    bad = [c for c in extra if c not in DIGITS + PUNCTUATION]
    if bad:
        raise ValueError(f"not in the character set: {' '.join(bad)}")
    if len(set(chars)) != len(chars):
        raise ValueError("a character is listed twice")
    return chars
