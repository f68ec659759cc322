"""The page's own checks of its inputs, and how a refusal reads. Everything here turns an
input down before the model layer sees it, in the words of the page ("upload", "tick");
where ``model`` makes a check itself (``model.synthesis.references``: the letters, their
number, their commands; the SVG files' contents) its ``GlyphError`` is shown as it is."""
from __future__ import annotations

import math
import os
import re

from model.outline.charset import LETTERS
from model.outline.glyph import GlyphError
from model.synthesis import fontmeta
from model.synthesis.limits import LICENCE_POLICIES
from model.synthesis.settings import DEFAULTS, LIMITS

MAX_UPLOAD_BYTES = 5 * 1024 * 1024
# the model's ranges (``model.synthesis.settings.LIMITS``): the sliders' bounds and the handlers' checks
MAX_SAMPLES = LIMITS.max_samples
MAX_TEMPERATURE = LIMITS.max_temperature
MAX_SEED = LIMITS.max_seed
MAX_REFERENCES = LIMITS.max_references
# the longest text each free-text input takes (the UI's max_length and the handlers' check alike)
MAX_TEXT = LIMITS.max_text  # the type tester
MAX_WORD = LIMITS.max_word  # the interpolation's preview word
MAX_QUERY = 100  # the map's search box
MAX_NAME = 200  # a font's name (Font A / B, the selected font)
MAX_LETTERS = 64  # "which letter each file is"
MAX_FAMILY_TEXT = 64  # the "Font name" field (a family itself: at most fontmeta.MAX_FAMILY = 31)


class Refused(Exception):
    """An input the page turns down with a message; results on screen stay."""


def message(e: Exception) -> str:
    """What the person reads of an error: the text of a refusal, else its kind and text."""
    if isinstance(e, (GlyphError, Refused, FileNotFoundError)):
        return str(e)
    return f"{type(e).__name__}: {e}"


def quoted(text, limit: int = 60) -> str:
    """``text`` as a message quotes it: one line, control characters shown as '?', cut to
    ``limit`` characters."""
    text = "".join(c if c.isprintable() else "?" for c in str(text))
    return "'" + (text if len(text) <= limit else text[:limit] + "…") + "'"


def limited(text, limit: int, what: str) -> str:
    """A free-text input, refused when longer than ``limit`` characters (before any work)."""
    if text is None:
        return ""
    if not isinstance(text, str):
        raise Refused(f"{what} must be text")
    if len(text) > limit:
        raise Refused(f"{what} is {len(text):,} characters long; at most {limit:,}")
    return text


def _number(v, what: str) -> float:
    try:
        v = float(v)
    except (TypeError, ValueError):
        raise Refused(f"{what} must be a number, not {quoted(v, 20)}") from None
    if not math.isfinite(v):
        raise Refused(f"{what} must be a finite number, not {v}")
    return v


def whole(v, low: int, high: int, what: str) -> int:
    """An integer input within [low, high] (NaN, infinities and fractions refused)."""
    x = _number(v, what)
    if x != int(x) or not low <= x <= high:
        raise Refused(f"{what} must be a whole number within {low} and {high:,}, not {v}")
    return int(x)


def seed(v) -> int:
    return whole(0 if v is None else v, 0, MAX_SEED, "the seed")


def settings(refine, seed_, samples_, text) -> tuple:
    """A generating endpoint's settings (refine, seed, samples, type tester text), checked
    before any work starts."""
    return (flag(refine, "the refine checkbox"), seed(seed_), samples(samples_),
            limited(text, MAX_TEXT, "the type tester text"))


def family(name) -> str | None:
    """The "Font name" field: None (left empty) for the name the command line gives by
    default, else the family as ``--family`` takes it (``fontmeta.check_family``: letters,
    digits and spaces, at most 31 characters; its refusal, in the field's name)."""
    name = limited(name, MAX_FAMILY_TEXT, "the font name")
    if not name.strip():
        return None
    return fontmeta.check_family(name, "the font name")


def licences(policy) -> str:
    """The licence switch: "ofl" (the default, also for an API call that sends nothing) or
    "any", as ``--licences`` takes them (``Settings.licences``)."""
    if policy is None:
        return DEFAULTS.licences
    if not isinstance(policy, str) or policy not in LICENCE_POLICIES:
        raise Refused(f"the licence switch is one of {', '.join(LICENCE_POLICIES)}, not {quoted(policy, 20)}")
    return policy


def flag(v, what: str = "a checkbox") -> bool:
    """A checkbox's value: True or False, nothing else — not nothing (None), a number, "nan"
    or a list, which Python would take for true or false without a word."""
    if isinstance(v, bool):
        return v
    raise Refused(f"{what} is true or false, not {'nothing' if v is None else quoted(v, 20)}")


def without_folders(msg: str, uploads) -> str:
    """``msg`` with every upload's server path cut to the file's own name: the person never
    saw the server's temporary folders."""
    for path in uploads:
        if path:
            msg = msg.replace(str(path), os.path.basename(str(path)))
    return msg


def upload_path(f, default=None):
    """An upload's path on the server (Gradio gives a str, older clients an object with ``name``)."""
    return f if isinstance(f, str) else getattr(f, "name", default)


def _size(path: str, what: str):
    size = os.path.getsize(path)
    if size > MAX_UPLOAD_BYTES:
        raise Refused(f"{os.path.basename(path)} is {size / 2**20:.1f} MB; a {what} may be at most 5 MB.")


def svg_files(paths: list):
    if not paths:
        raise Refused(f"upload 1 to {MAX_REFERENCES} SVG files, one glyph each")
    if len(paths) > MAX_REFERENCES:
        raise Refused(f"{len(paths)} files: give at most {MAX_REFERENCES} reference glyphs")
    for p in paths:
        _size(p, "glyph file")


def font_file(path: str | None) -> str:
    if not path:
        raise Refused("upload a font file (TTF, OTF, TTC or Type 1)")
    _size(path, "font file")
    return path


def letters_per_file(spec: str | None, files: int) -> list | None:
    """The SVG tab's "which letter each file is": one character per file, ``?`` for the one
    its name says; empty: all from the names (None)."""
    spec = re.sub(r"[\s,]+", "", limited(spec, MAX_LETTERS, "the letters of the files"))
    if not spec:
        return None
    if len(spec) != files:
        raise Refused(f"{len(spec)} characters for {files} files: give one per file, in order "
                      "(? takes the file name's), or leave the box empty")
    return [None if c == "?" else c for c in spec]


def ticked_letters(ticked, chars: str = LETTERS) -> str:
    """The ticked reference characters in the order of ``chars`` (the checkpoint's set:
    the letters in alphabet order, then its digits and marks)."""
    chars = "".join(c for c in chars if c in (ticked or []))
    if not 1 <= len(chars) <= MAX_REFERENCES:
        raise Refused(f"tick 1 to {MAX_REFERENCES} reference characters, not {len(chars)}")
    return chars


def samples(n) -> int:
    return whole(n, 1, MAX_SAMPLES, "candidates per glyph")


def mix(t) -> float:
    t = _number(t, "λ")
    if not 0.0 <= t <= 1.0:
        raise Refused(f"λ must be within 0 and 1, not {t}")
    return t


def style_amounts(names, values, reach: float) -> dict:
    """The named style sliders' values, each a number within ±``reach`` → {name: amount}
    (the sliders at 0 left out)."""
    out = {}
    for name, v in zip(names, values):
        v = _number(v, f"the {name} slider")
        if not -reach <= v <= reach:
            raise Refused(f"the {name} slider goes from {-reach:g} to {reach:g}, not {v:g}")
        if v:
            out[name] = v
    return out


def temperature(t) -> float:
    t = _number(t, "the temperature")
    if not 0.0 < t <= MAX_TEMPERATURE:
        raise Refused(f"temperature must be within 0 and {MAX_TEMPERATURE:g}, not {t}")
    return t


def switchable(current, char, index) -> int:
    """A candidate switch needs a refined current font, one of its characters (``res.chars``)
    and one of that glyph's candidates: → the candidate's index."""
    if current is None:
        raise Refused("generate a font first")
    if index is None or not char:
        raise Refused("choose a glyph and one of its candidates")
    res = current["result"]
    if not res.refined:
        raise Refused("candidates can be switched once the glyphs are refined")
    pool = res.pool.get(char) if isinstance(char, str) and len(char) == 1 and char in res.chars else None
    if not pool:
        raise Refused(f"the current font has no candidates for {quoted(char, 4)}")
    return whole(index, 0, len(pool) - 1, f"the candidate of {char}")
