"""The output folder: the one writer of what ``python -m model.generate`` leaves in ``--out``.

The contract is ``docs/glyph-canvas.md``'s: ``svg/`` (the final, refined glyphs, one SVG
per character of the result's ``chars`` — the checkpoint's set — under
``model.outline.charset.svg_filename``: ``A_.svg``, ``a.svg``, ``zero.svg``,
``quotedbl.svg`` …), ``raw/`` (the best-scoring unrefined candidates, same names),
``font.otf`` (``model.outline.otf``) and ``summary.json``, which holds

- ``glyphs``, ``raw``: char → file, keyed by the character itself ("A", "0", ".", "\"");
  ``references``; ``seconds`` per stage; ``checkpoint``
  (relative to the repository where it lies inside it); ``font``, ``family``;
- ``commands`` per glyph, ``empty`` (glyphs drawn as nothing), ``advances_em``,
  ``latent`` (the code, 5 decimals), ``nearest_fonts`` (the 3 closest training fonts;
  ``nearest_by``: "references" — distance the references' L1 at 64² to the same letters of
  that font — or "code" — distance in latent space), ``target`` (what the images the
  candidates were judged against are made of: [{source, weight}], ``model.synthesis.target``);
- ``scores``: per glyph the winning candidate's source, its L1 to the synthesized image
  before and after refinement and its command count (``model.synthesis.pool.score_entry``);
- ``sources`` and ``pool``: every candidate of every glyph, the chosen one marked;
- ``weighted``: the glyphs whose refined outline was then offset toward the ink their lending
  fonts predict (``model.synthesis.ink``: so they differ from their pool candidate's outline);
- ``composites``: each accented letter the fonts compose (``model.outline.composites``) →
  its components' glyph names [base, mark] (they have no SVG of their own: svg/ holds the
  drawn glyphs, ``svg-em/`` every glyph of the font), and ``coverage``: how many of GF Latin
  Core's code points the fonts map;
- ``notes`` and whatever ``extra`` adds (the interpolation's or random draw's settings).
"""
from __future__ import annotations

import errno
import json
import logging
import os
import re
import shutil
import tempfile
import time
import warnings
from contextlib import contextmanager
from dataclasses import replace

from model import ROOT
from model.outline.charset import LATIN_CORE, glyph_name, svg_filename
from model.outline.glyph import GlyphError, command_count, path_data, svg_document
from model.outline import fontinfo
from model.outline.fontfiles import FILES, composed, write_fonts
from model.synthesis import fontmeta
from model.synthesis.settings import FORMATS
from model.synthesis.pool import candidate_row


def _checkpoint_name(checkpoint: str) -> str:
    return os.path.relpath(checkpoint, ROOT) if checkpoint.startswith(ROOT) else checkpoint


NEED_BYTES = FORMATS.need_bytes  # free space a result needs (a 75-glyph folder takes 1.5 MB; room for more)
DEEPEST = FORMATS.deepest  # the longest path a result holds below its folder (font.ufo/glyphs/<name>.glif)
TMP_TAG = ".tmp-"  # a folder being written: .NAME.tmp-PID-XXXXXXXX beside --out
OLD_TAG = ".old-"  # an earlier output being replaced: .NAME.old-PID-XXXXXXXX
LEGACY_AGE = FORMATS.legacy_age  # seconds after which a temporary folder of a run that named no pid is stale


def _name_max(folder: str) -> int:
    try:
        return os.pathconf(folder, "PC_NAME_MAX")
    except (OSError, ValueError):
        return 255


def _path_max(folder: str) -> int:
    try:
        return os.pathconf(folder, "PC_PATH_MAX")
    except (OSError, ValueError):
        return 4096


def check_out(out: str) -> str:
    """``out`` if a result can be written there, checked before any work: a folder that does
    not exist yet (its nearest existing parent a writable folder), an empty folder, or an
    earlier output folder (it holds ``summary.json``; it is replaced whole); its name short
    enough for the file system with the temporary name beside it and the deepest file inside,
    and ``NEED_BYTES`` free there. GlyphError("output") otherwise."""
    if not out or not out.strip():
        raise GlyphError("output", "--out is empty: name the folder to write")
    if "\0" in out:
        raise GlyphError("output", "--out holds a NUL character")
    path = os.path.abspath(out)
    shown = out if len(out) <= 80 else out[:40] + "…" + out[-20:]
    if os.path.lexists(path):
        if not os.path.isdir(path):
            raise GlyphError("output", f"--out {shown}: not a folder (a file is there)")
        try:
            entries = os.listdir(path)
        except OSError as e:
            raise GlyphError("output", f"--out {shown}: cannot be read ({e.strerror})") from None
        if entries and "summary.json" not in entries:
            raise GlyphError("output", f"--out {shown}: not empty and not an earlier output folder "
                                       f"(it holds {', '.join(sorted(entries)[:3])}…); choose another folder")
        parent = os.path.dirname(path)
    else:
        parent = os.path.dirname(path)
        while not os.path.lexists(parent):
            parent = os.path.dirname(parent)
        if not os.path.isdir(parent):
            raise GlyphError("output", f"--out {shown}: {parent} is a file, not a folder")
    base = os.path.basename(path)
    longest = max((len(p.encode()) for p in path.split(os.sep)), default=0)
    limit = _name_max(parent)
    if len(f".{base}{OLD_TAG}{os.getpid()}-XXXXXXXX".encode()) > limit or longest > limit:
        raise GlyphError("output", f"--out {shown}: a folder name of {len(base.encode())} bytes is too long "
                                   f"(this file system takes {limit}, and the temporary name beside it needs "
                                   f"{len(OLD_TAG) + 18} more)")
    if len(path.encode()) + DEEPEST > _path_max(parent):
        raise GlyphError("output", f"--out {shown}: the path is too long ({len(path.encode())} bytes; the files "
                                   f"inside need {DEEPEST} more of the {_path_max(parent)} allowed)")
    try:  # the one sure test of writability: make (and remove) a folder there
        os.rmdir(tempfile.mkdtemp(prefix=".dvf-probe-", dir=parent))
    except OSError as e:
        raise GlyphError("output", f"--out {shown}: cannot write in {parent} ({e.strerror})") from None
    try:
        free = shutil.disk_usage(parent).free
    except OSError:
        free = NEED_BYTES
    if free < NEED_BYTES:
        raise GlyphError("output", f"--out {shown}: only {free // 1024} kB free in {parent} "
                                   f"(a result needs {NEED_BYTES >> 20} MB)")
    return path


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # another user's process: alive
        return True
    return True


def remove_stale(out: str) -> list:
    """Remove the temporary folders (``.NAME.tmp-PID-…``, ``.NAME.old-PID-…``) that runs into
    the same ``out`` left when they were killed: those whose process is gone (and those of
    runs before the pid was recorded, once an hour old) → the folders removed."""
    parent, base = os.path.dirname(out), os.path.basename(out)
    pattern = re.compile(rf"^\.{re.escape(base)}({re.escape(TMP_TAG)}|{re.escape(OLD_TAG)})(?:(\d+)-)?[^/]+$")
    removed = []
    try:
        names = os.listdir(parent)
    except OSError:
        return removed
    for n in names:
        m = pattern.match(n)
        if not m:
            continue
        p = os.path.join(parent, n)
        if not os.path.isdir(p) or os.path.islink(p):
            continue
        if m.group(2) is not None:
            stale = int(m.group(2)) != os.getpid() and not _alive(int(m.group(2)))
        else:
            try:
                stale = time.time() - os.path.getmtime(p) > LEGACY_AGE
            except OSError:
                stale = False
        if stale:
            shutil.rmtree(p, ignore_errors=True)
            removed.append(p)
    return removed


def _replace(tmp: str, out: str) -> None:
    """Move the finished folder ``tmp`` to ``out``; an earlier ``out`` is removed only after."""
    if not os.path.lexists(out):
        os.rename(tmp, out)
        return
    old = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}{OLD_TAG}{os.getpid()}-", dir=os.path.dirname(out))
    os.rmdir(old)
    os.rename(out, old)
    os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


class _Collect(logging.Handler):
    def __init__(self):
        super().__init__(logging.WARNING)
        self.messages = []

    def emit(self, record):
        try:
            self.messages.append(f"{record.name}: {record.getMessage()}")
        except Exception:  # a record whose arguments do not format
            self.messages.append(f"{record.name}: {record.msg}")


@contextmanager
def font_warnings(into: list):
    """Keep fontTools' warnings (its loggers and Python warnings) off stderr while the block
    runs: appended to ``into`` (for summary.json's notes) instead, each once."""
    log = logging.getLogger("fontTools")
    handler, saved = _Collect(), (log.propagate, list(log.handlers), log.level)
    log.handlers, log.propagate = [handler], False
    if log.level == logging.NOTSET or log.level > logging.WARNING:
        log.setLevel(logging.WARNING)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            yield into
        finally:
            log.propagate, log.handlers = saved[0], saved[1]
            log.setLevel(saved[2])
            found = handler.messages + [f"{w.category.__name__}: {w.message}" for w in caught
                                        if not issubclass(w.category, (ResourceWarning, DeprecationWarning,
                                                                       PendingDeprecationWarning))]
            for m in dict.fromkeys(" ".join(x.split()) for x in found):
                if m not in into:
                    into.append(m)


def write(res, out: str, checkpoint: str, name: str = "DeepVecFont Generated", extra: dict | None = None) -> dict:
    """Write a result's folder at ``out`` → the summary written. The folder is written next
    to ``out`` under a temporary name that holds this process's id (``.NAME.tmp-PID-…``) and
    renamed at the end, so a failure (a full disk) leaves no half-written folder and an earlier
    output whole, and the next run into the same ``out`` removes what a killed run left
    (``remove_stale``); OSError is raised as GlyphError("output"), one line; fontTools'
    warnings go into summary.json's notes, not to stderr."""
    out = check_out(out)
    tmp = None
    try:
        os.makedirs(os.path.dirname(out), exist_ok=True)
        stale = remove_stale(out)
        tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}{TMP_TAG}{os.getpid()}-", dir=os.path.dirname(out))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o777 & ~umask)  # a folder like any other the user makes, not mkdtemp's 0700
        summary = _write_into(res, tmp, checkpoint, name, extra, stale)
        _replace(tmp, out)
    except OSError as e:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
        why = e.strerror or str(e)
        if e.errno == errno.ENOSPC:
            why += " (the disk is full)"
        raise GlyphError("output", f"cannot write {out}: {why}") from None
    except BaseException:
        if tmp:
            shutil.rmtree(tmp, ignore_errors=True)
        raise
    return summary


def _write_into(res, out: str, checkpoint: str, name: str, extra: dict | None, stale=()) -> dict:
    name = fontmeta.font_family(name)
    logged = []
    os.makedirs(os.path.join(out, "svg"), exist_ok=True)
    os.makedirs(os.path.join(out, "raw"), exist_ok=True)
    glyphs, raw = {}, {}
    chars = res.chars
    info = res.info or replace(fontinfo.DEFAULT, notes=[])
    final, advances = dict(res.final), dict(res.advances)
    squeezed = fontmeta.fit_monospace(final, advances, info, res.kept)
    for c in chars:
        fn = svg_filename(c)
        with open(os.path.join(out, "svg", fn), "w") as f:
            f.write(svg_document(path_data(final.get(c) or [])))
        with open(os.path.join(out, "raw", fn), "w") as f:
            f.write(svg_document(path_data(res.raw.get(c) or [])))
        glyphs[c], raw[c] = f"svg/{fn}", f"raw/{fn}"
    prov = fontmeta.provenance(res)
    with font_warnings(logged):
        data = write_fonts(out, {c: o for c, o in final.items() if o}, advances, name, info, prov)
    res.composed, res.composed_advances = composed(data)
    with open(os.path.join(out, "PROVENANCE.txt"), "w") as f:
        f.write(fontmeta.provenance_text(prov, name))
    summary = {
        "glyphs": glyphs, "raw": raw, "references": list(res.references), "seconds": res.seconds,
        "checkpoint": _checkpoint_name(checkpoint), "font": "font.otf", "family": name,
        "commands": {c: command_count(res.final.get(c) or []) for c in chars},
        "scores": res.scores, "nearest_fonts": [{"name": n, "distance": round(d, 4)} for n, d in res.closest],
        "nearest_by": res.retrieval.by if res.retrieval is not None else None,
        "target": [{"source": n, "weight": round(w, 4)} for n, w in res.target],
        "advances_em": {c: round(v, 4) for c, v in advances.items()},
        "fonts": dict(FILES), "metrics": _metrics(data, squeezed), "provenance": prov,
        "empty": [c for c in chars if not res.final.get(c)],
        "weighted": list(res.weighted),
        "composites": {c: [base for base, _, _ in data.components[glyph_name(c)]] for c in res.composed
                       if glyph_name(c) in data.components},
        "coverage": {"glyph_set": "GF Latin Core", "covered": sum(c in data.order for c in LATIN_CORE),
                     "of": len(LATIN_CORE)},
        "notes": list(res.notes) + [f"fontTools: {m}" for m in logged] +
        [f"removed {os.path.basename(p)}, left by a run that was killed" for p in stale],
        "latent": [round(float(v), 5) for v in res.z],
        "sources": list(res.sources),
        "pool": {c: [{**candidate_row(x, stage=True), "chosen": i == res.choice.get(c)}
                     for i, x in enumerate(res.pool.get(c, []))] for c in chars},
    }
    summary.update(extra or {})
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return summary


def _metrics(data, squeezed: list) -> dict:
    """What summary.json says of the fonts' metrics, names and kerning (units per em 1000)."""
    info = data.info
    return {"source": info.source, "units_per_em": 1000, "ascender": data.line[0], "descender": data.line[1],
            "line_gap": data.line[2], "win": list(data.win), "x_height": data.x_height,
            "cap_height": data.cap_height, "weight_class": info.weight_class, "width_class": info.width_class,
            "italic_angle": round(info.italic_angle, 2), "monospace": bool(info.fixed_pitch),
            "condensed_to_fit": squeezed, "family": data.names["familyName"], "style": data.names["styleName"],
            "full_name": data.names["fullName"], "unique_id": data.names["uniqueFontIdentifier"],
            "kerning_pairs": len(data.kerning)}
