"""Reference glyphs: what a few-shot font is made from, read from a font file or SVG files.

The one owner of what counts as a valid set of references:
- 1 to ``MAX_REFERENCES`` (8, the most the encoder was trained on: ``model.nets``) of the
  characters the checkpoint draws (its ``cfg.chars``: the 52 letters A–Z, a–z, and for a
  checkpoint of the wider set the digits and punctuation too), each at most once
  (``check_chars``, ``check_count``); without a checkpoint to ask, any character of the
  widest set (``model.outline.charset.FULL``) passes;
- no reference over the checkpoint's command limit (``check_commands``);
- from a font, every asked-for character present (``from_font``); from SVG, the characters
  the files name (``from_svg``, via ``model.outline.svg``), held to the same set.
A broken rule raises ``GlyphError`` with its reason: ``references``, ``unreadable``,
``missing-letters``, ``too-many-commands`` (the SVG reader adds its own).

``References`` carries the canonical outlines, the advances where the source knows them
(a font does; SVG files may), notes for the person and the source's name.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field

from model.outline.fonts import open_font
from model.outline.charset import DIGITS, FULL, LETTERS, PUNCTUATION
from model.outline.glyph import GlyphError, command_count, encode
from model.outline.files import read_bytes
from model.outline import fontinfo
from model.outline.fontinfo import FontInfo
from model.outline.svg import DEFAULT_MAX_BYTES, read_svg_glyphs
from model.synthesis.settings import LIMITS

MAX_REFERENCES = LIMITS.max_references  # the most reference glyphs the encoder reads


@dataclass
class References:
    chars: list  # characters
    outlines: dict  # char → canonical outline
    advances: dict = field(default_factory=dict)  # char → em, where known
    notes: list = field(default_factory=list)
    source: str = ""
    info: FontInfo | None = None  # the font file's metrics and style (None for SVG references)
    guessed: list = field(default_factory=list)  # SVG files that state no advance: where they sit across is assumed
    monospace: bool | None = None  # a monospace design (None: judged by the advances, ``monospaced``)

    def tensors(self, max_commands):
        return {c: encode(self.outlines[c], max_commands) for c in self.chars}

    @property
    def monospaced(self) -> bool:
        """Whether the references come from a monospace design: as their font file says, as
        ``monospace`` says where it is set (SVG references: em-box exports that state one
        advance), else whether two or more of them have advances that agree within
        ``fontinfo.MONO_TOLERANCE`` of the widest."""
        if self.info is not None:
            return bool(self.info.fixed_pitch)
        if self.monospace is not None:
            return self.monospace
        return one_cell([a for a in self.advances.values() if a])


def one_cell(advances: list) -> bool:
    """Two or more advances that agree within ``fontinfo.MONO_TOLERANCE`` of the widest."""
    known = [float(a) for a in advances]
    return len(known) >= 2 and max(known) - min(known) <= fontinfo.MONO_TOLERANCE * max(known)


def check_count(n: int, what: str = "glyphs") -> None:
    if not 1 <= n <= MAX_REFERENCES:
        raise GlyphError("references", f"give 1 to {MAX_REFERENCES} reference {what}, not {n}")


def _what_is_allowed(allowed: str) -> str:
    """The set of characters ``allowed``, said for a person."""
    if allowed == LETTERS:
        return "letters A–Z or a–z (this checkpoint draws letters only)"
    parts = ["letters A–Z, a–z"]
    if all(c in allowed for c in DIGITS):
        parts.append("digits 0–9")
    marks = [c for c in PUNCTUATION if c in allowed]
    if marks:
        parts.append(" ".join(marks))
    return "characters the checkpoint draws: " + ", ".join(parts)


def check_chars(chars: str, allowed: str = FULL) -> list:
    """The reference characters of a string (white space ignored), checked against the
    characters the checkpoint draws (``allowed``: its ``cfg.chars``)."""
    chars = [c for c in chars if not c.isspace()]
    bad = [c for c in chars if c not in allowed]
    if bad:
        raise GlyphError("references", f"references must be {_what_is_allowed(allowed)}, not {' '.join(bad)}")
    if len(set(chars)) != len(chars):
        raise GlyphError("references", "a reference character is given twice")
    check_count(len(chars), "characters")
    return chars


def check_commands(outlines: dict, max_commands: int) -> None:
    for c, o in outlines.items():
        n = command_count(o)
        if n > max_commands:
            raise GlyphError("too-many-commands", f"reference '{c}' has {n} drawing commands; the model reads "
                             f"at most {max_commands} (simplify the outline)")


def from_font(path: str, chars: str, face: int, max_commands: int, allowed: str = FULL) -> References:
    """The glyphs ``chars`` of face ``face`` of a font file; ``allowed``: the checkpoint's set."""
    faces = open_font(path)
    if not 0 <= face < len(faces):
        raise GlyphError("unreadable", f"{path}: no face {face}")
    f = faces[face]
    chars = check_chars(chars, allowed)
    name = os.path.basename(path)
    missing = [c for c in chars if not f.has(c)]
    if missing and len(f.missing(LETTERS)) == len(LETTERS):
        raise GlyphError("symbol-cmap", f"{name} is a symbol or dingbat font: it has none of the letters A–Z a–z")
    if missing:
        raise GlyphError("missing-letters", f"{name} has no glyph for {' '.join(missing)}")
    outlines = {c: f.outline(c) for c in chars}
    heavy = [c for c, o in outlines.items() if command_count(o) > max_commands]
    if len(heavy) > 1 and len(heavy) * 4 >= 3 * len(outlines):
        raise GlyphError("symbol-cmap", f"{name} looks like a symbol or dingbat font: its {' '.join(heavy)} are "
                                        f"pictures of more than {max_commands} drawing commands, not letters")
    check_commands(outlines, max_commands)
    notes = []
    if f.metadata.get("variable_axes"):
        axes = ", ".join(f"{k} {v:g}" for k, v in f.metadata["variable_axes"].items())
        notes.append(f"{os.path.basename(path)} is a variable font: its default instance ({axes}) was read")
    return References(chars, outlines, {c: f.advance(c) for c in chars}, notes,
                      source=f.metadata.get("full_name") or os.path.basename(path), info=f.info())


def from_svg(files: list, chars: str | None, max_commands: int, allowed: str = FULL, scale: float = 1.0,
             shift_em: float = 0.0) -> References:
    """``files``: paths, or (file name, bytes) pairs; ``chars``: the character of each file
    (None: from the file names); ``allowed``: the checkpoint's set; ``scale``, ``shift_em``:
    a person's correction of the placement (``model.outline.svg.placement.adjusted``)."""
    items = [(os.path.basename(p), read_bytes(p, "SVG file", DEFAULT_MAX_BYTES)) if isinstance(p, str) else p
             for p in files]
    check_count(len(items), "SVG files")
    outlines, notes, advances, guessed, stated = read_svg_glyphs(items, list(chars) if chars else None, scale=scale,
                                                                 shift_em=shift_em)
    check_chars("".join(outlines), allowed)
    check_commands(outlines, max_commands)
    order = [c for c in allowed if c in outlines]
    # monospace only where every file states its advance (a font editor's em-box export)
    mono = len(stated) == len(outlines) and one_cell([advances[c] for c in stated])
    return References(order, outlines, advances, notes, source="SVG references", guessed=list(guessed),
                      monospace=mono)
