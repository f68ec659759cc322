"""Which letter an SVG file is, from its file name.

``char_from_filename(name) -> str | None``: ``A_.svg`` → "A" (UFO), ``a.svg`` → "a",
``uni0041.svg`` → "A", ``glyph-A.svg`` → "A", AGL names (``ampersand.svg`` → "&"); None
when the name does not say.
"""
from __future__ import annotations

import os
import re

from fontTools.agl import toUnicode

_UFO_UPPER = re.compile(r"([A-Z])_")
_HEX_NAME = re.compile(r"(?:uni|u|U\+|u\+)([0-9A-Fa-f]{4,6})")


def _single_char(token: str) -> str | None:
    if not token:
        return None
    if len(token) == 1 and token.isprintable() and not token.isspace():
        return token
    if len(token) == 2 and token[1] == "_" and token[0].isupper():
        return token[0]
    m = _HEX_NAME.fullmatch(token)
    if m:
        code = int(m.group(1), 16)
        if 0x20 <= code <= 0x10FFFF and not 0xD800 <= code <= 0xDFFF:
            return chr(code)
    return None


def char_from_filename(name: str | os.PathLike) -> str | None:
    """The character a glyph file is named after, or None when the name does not say.

    UFO file names (``A_.svg`` for "A", since "A.svg" and "a.svg" collide on
    case-insensitive file systems), bare letters, ``uniXXXX``/``uXXXXX``, AGL glyph names
    (``ampersand``, ``A.ss01``) and a letter after a prefix (``glyph-A``, ``MyFont_a``)."""
    stem = os.path.basename(os.fspath(name))
    if stem.lower().endswith(".svg"):
        stem = stem[:-4]
    stem = stem.strip()
    direct = _single_char(stem)
    if direct:
        return direct
    glyph_name = _UFO_UPPER.sub(r"\1", stem)
    try:
        uni = toUnicode(glyph_name)
    except Exception:  # toUnicode is lenient, but a stray name must never escape as an error
        uni = ""
    if len(uni) == 1 and uni.isprintable():
        return uni
    if len(uni) > 1:
        return None  # a ligature or sequence: a real glyph name, just not one character
    tokens = [t for t in re.split(r"[-\s.]+", stem) if t]
    for token in reversed(tokens):
        c = _single_char(token)
        if c:
            return c
    # underscores as separators only after the UFO reading failed ("glyph_A", "Font_Bold_a")
    tokens = [t for t in re.split(r"[-\s._]+", stem) if t]
    if len(tokens) > 1:
        for token in reversed(tokens):
            if len(token) == 1 and token.isalpha():
                return token
    return None
