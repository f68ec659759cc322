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
- ``notes`` and whatever ``extra`` adds (the interpolation's or random draw's settings).
"""
from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import replace

from model import ROOT
from model.outline.charset import svg_filename
from model.outline.glyph import GlyphError, command_count, path_data, svg_document
from model.outline import fontinfo
from model.outline.fontfiles import FILES, write_fonts
from model.synthesis import fontmeta
from model.synthesis.pool import candidate_row


def _checkpoint_name(checkpoint: str) -> str:
    return os.path.relpath(checkpoint, ROOT) if checkpoint.startswith(ROOT) else checkpoint


def check_out(out: str) -> str:
    """``out`` if a result can be written there, checked before any work: a folder that does
    not exist yet (its nearest existing parent a writable folder), an empty folder, or an
    earlier output folder (it holds ``summary.json``; it is replaced whole). GlyphError
    ("output") otherwise."""
    if not out or not out.strip():
        raise GlyphError("output", "--out is empty: name the folder to write")
    path = os.path.abspath(out)
    if os.path.lexists(path):
        if not os.path.isdir(path):
            raise GlyphError("output", f"--out {out}: not a folder (a file is there)")
        entries = os.listdir(path)
        if entries and "summary.json" not in entries:
            raise GlyphError("output", f"--out {out}: not empty and not an earlier output folder "
                                       f"(it holds {', '.join(sorted(entries)[:3])}…); choose another folder")
        parent = os.path.dirname(path)
    else:
        parent = os.path.dirname(path)
        while not os.path.lexists(parent):
            parent = os.path.dirname(parent)
        if not os.path.isdir(parent):
            raise GlyphError("output", f"--out {out}: {parent} is a file, not a folder")
    try:  # the one sure test of writability: make (and remove) a folder there
        os.rmdir(tempfile.mkdtemp(prefix=".dvf-probe-", dir=parent))
    except OSError as e:
        raise GlyphError("output", f"--out {out}: cannot write in {parent} ({e.strerror})") from None
    return path


def _replace(tmp: str, out: str) -> None:
    """Move the finished folder ``tmp`` to ``out``; an earlier ``out`` is removed only after."""
    if not os.path.lexists(out):
        os.rename(tmp, out)
        return
    old = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}.old-", dir=os.path.dirname(out))
    os.rmdir(old)
    os.rename(out, old)
    os.rename(tmp, out)
    shutil.rmtree(old, ignore_errors=True)


def write(res, out: str, checkpoint: str, name: str = "DeepVecFont Generated", extra: dict | None = None) -> dict:
    """Write a result's folder at ``out`` → the summary written. The folder is written next
    to ``out`` under a temporary name and renamed at the end, so a failure (a full disk)
    leaves no half-written folder and an earlier output whole; OSError is raised as
    GlyphError("output")."""
    out = check_out(out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    tmp = tempfile.mkdtemp(prefix=f".{os.path.basename(out)}.tmp-", dir=os.path.dirname(out))
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o777 & ~umask)  # a folder like any other the user makes, not mkdtemp's 0700
    try:
        summary = _write_into(res, tmp, checkpoint, name, extra)
        _replace(tmp, out)
    except OSError as e:
        shutil.rmtree(tmp, ignore_errors=True)
        raise GlyphError("output", f"cannot write {out}: {e.strerror or e}") from None
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return summary


def _write_into(res, out: str, checkpoint: str, name: str, extra: dict | None) -> dict:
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
    data = write_fonts(out, {c: o for c, o in final.items() if o}, advances, name, info, prov)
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
        "notes": res.notes, "latent": [round(float(v), 5) for v in res.z],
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
