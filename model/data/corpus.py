"""The font corpus as a dataset: from font files to the shards ``model.data.dataset`` reads.

    python -m model.data build --fonts DIR [DIR ...] [--packages LIST] [--fontsource DIR]
                               --out DIR [--max-commands 50] [--image-size 64] [--workers 2]
                               [--chars letters|full]
    python -m model.data stats DIR
    python -m model.data export-svg FONT --out DIR [--face N]

The corpus is two lists (``scripts/``): Debian font packages (``--packages``: only files
those packages installed are read) and the Google Fonts families the npm registry packages
as ``@fontsource/*`` (``--fontsource``: the folder ``scripts/fetch_fontsource.py`` fills,
one sub-folder per package with its ``source.json``). Every kept font records its source
(``debian`` / ``fontsource``), package and licence in ``index.json``.

A font is kept when it has all 52 letters within the command limit, drawn with curves and
not unicase; digits and punctuation of the set that it lacks (or that exceed the limit, or
cannot be drawn) are masked (``present``), not a reason to drop it. Duplicates are dropped:
the same outlines (a hash of the letters' commands), or a Google Fonts design Debian already
ships (the same full name). The split is by family and by twins (``model.data.twins``): a
family, and every font within mean L1 0.01 of it on A B a b, lands on one side.
"""
from __future__ import annotations

import hashlib
import json
import multiprocessing as mp
import os
import re
import subprocess
import sys
import time
from collections import Counter

import numpy as np
from tqdm import tqdm

from model.data import licences, twins
from model.data.dataset import SHARD_FONTS
from model.outline.charset import FULL, LETTERS, check_charset, glyph_name, svg_filename
from model.outline.fontinfo import name_text
from model.outline.fonts import FONT_EXTENSIONS, open_font, sniff_format
from model.outline.glyph import (CURVE, DEFAULT_MAX_COMMANDS, END, GlyphError, GlyphTensor, command_count,
                                 encode, path_data, render, svg_document)

TEST_PERCENT = 10
DROP_REASONS = ("unreadable", "corrupt", "symbol-cmap", "missing-letters", "empty-glyph",
                "too-many-commands", "unicase", "no-curves", "duplicate")
VERSION = 2


# ------------------------------------------------------------------------ the sources


def package_files(list_file: str) -> dict[str, str]:
    """Real path → Debian package, for the font files the packages named in ``list_file``
    installed."""
    names = [n for n in open(list_file).read().split() if not n.startswith("#")]
    out = {}
    for name in names:
        listed = subprocess.run(["dpkg", "-L", name], capture_output=True, text=True).stdout
        for p in listed.splitlines():
            if p.lower().endswith(FONT_EXTENSIONS) and os.path.isfile(p):
                out.setdefault(os.path.realpath(p), name)
    return out


def fontsource_files(folder: str) -> dict[str, dict]:
    """Real path → {package, version, license, attribution} for the fonts a fontsource
    fetch wrote (one sub-folder per package, described by its ``source.json``)."""
    out = {}
    for name in sorted(os.listdir(folder)):
        meta_path = os.path.join(folder, name, "source.json")
        if not os.path.isfile(meta_path):
            continue
        with open(meta_path) as f:
            meta = json.load(f)
        info = {"source": "fontsource", "package": meta.get("package", f"@fontsource/{name}"),
                "version": meta.get("version"), "license": meta.get("license"),
                "attribution": (meta.get("attribution") or "")[:300]}
        for file in meta.get("files", []):
            path = os.path.realpath(os.path.join(folder, name, file))
            if os.path.isfile(path):
                out[path] = info
    return out


def scan(folders, only=None) -> list[str]:
    """Font files under the folders, recursively; symlinks resolved and deduplicated; if
    ``only`` is given, just the files in it."""
    seen, out = set(), []
    for folder in folders:
        for root, dirs, files in os.walk(folder, followlinks=False):
            dirs.sort()
            for name in sorted(files):
                if name.lower().endswith(FONT_EXTENSIONS):
                    real = os.path.realpath(os.path.join(root, name))
                    if real not in seen and os.path.isfile(real) and (only is None or real in only):
                        seen.add(real)
                        out.append(real)
    return sorted(out)


# ------------------------------------------------------------------------- one file


def _normalised_shape(tensor: GlyphTensor):
    n = tensor.length
    pts = tensor.pos[:n]
    lo, hi = pts.min(0), pts.max(0)
    return tensor.types[:n].tobytes(), (pts - lo) / np.maximum(hi - lo, 1e-6)


def is_unicase(tensors: list[GlyphTensor], min_pairs: int = 20) -> bool:
    """Upper and lower case drawn alike (unicase, small caps): the same commands and, scaled
    to their boxes, the same points, for most of the 26 pairs."""
    same = 0
    for i in range(26):
        tu, pu = _normalised_shape(tensors[i])
        tl, pl = _normalised_shape(tensors[26 + i])
        if tu == tl and np.abs(pu - pl).max() < 0.03:
            same += 1
    return same >= min_pairs


def outline_hash(tensors: list[GlyphTensor]) -> str:
    """A hash of the letters' commands and points (1/20,000 em): equal for the same design
    shipped twice."""
    h = hashlib.sha1()
    for t in tensors[:len(LETTERS)]:
        n = t.length
        h.update(t.types[:n].tobytes())
        h.update(np.round(t.pos[:n].astype(np.float64) * 2e4).astype(np.int64).tobytes())
        h.update(np.round(t.args[:n, :4].astype(np.float64) * 2e4).astype(np.int64).tobytes())
    return h.hexdigest()


def _blank(max_commands: int) -> GlyphTensor:
    rows = max_commands + 1
    return GlyphTensor(np.full(rows, END, np.int8), np.zeros((rows, 6), np.float32),
                       np.zeros((rows, 2), np.float32))


def face_tensors(face, max_commands: int, chars: str = LETTERS) -> tuple[list[GlyphTensor], np.ndarray]:
    """The glyphs of ``chars`` of a face as tensors and which of them are present, or
    GlyphError with the first reason that fails. The letters must all be there and fit;
    another glyph that is missing, empty, broken or over the limit is a blank, masked."""
    missing = face.missing(LETTERS)
    if missing:
        raise GlyphError("missing-letters", f"{os.path.basename(face.path)}: missing {''.join(missing)}")
    tensors, present = [], np.zeros(len(chars), bool)
    for i, c in enumerate(chars):
        if c in LETTERS:
            outline = face.outline(c)
            n = command_count(outline)
            if n > max_commands:
                raise GlyphError("too-many-commands", f"'{c}' needs {n} commands (limit {max_commands})")
        else:
            try:
                outline = face.outline(c) if face.has(c) else None
            except GlyphError:
                outline = None
            if outline is None or command_count(outline) > max_commands:
                tensors.append(_blank(max_commands))
                continue
        tensors.append(encode(outline, max_commands))
        present[i] = True
    return tensors, present


def _advances(face, chars: str, present: np.ndarray) -> np.ndarray:
    return np.array([face.advance(c) if ok else 0.0 for c, ok in zip(chars, present)], np.float32)


def licence_fields(face) -> dict:
    """What a face says of its copyright and licence, whole and unescaped: name IDs 0, 13 and
    14 of an OpenType face, a Type 1 face's Notice and Copyright."""
    font = getattr(face, "_font", None)
    if font is not None:
        return {"copyright": name_text(font, 0), "license_text": licences.cut(name_text(font, 13)),
                "license_url": name_text(font, 14)}
    notice = licences.clean(face.metadata.get("license") or "")
    return {"copyright": notice if "copyright" in notice.lower() or "(c)" in notice.lower() else "",
            "license_text": notice, "license_url": ""}


def _kept(face, path: str, tensors, present, chars: str) -> dict:
    refs = [path_data(tensors[chars.index(c)]) for c in twins.TWIN_CHARS]
    return {
        "status": "kept", "path": path, "face": face.index, "meta": {**face.metadata, **licence_fields(face)},
        "types": np.stack([t.types for t in tensors]),
        "args": np.stack([t.args for t in tensors]),
        "pos": np.stack([t.pos for t in tensors]),
        "lengths": np.array([t.length for t in tensors], np.int16),
        "advance": _advances(face, chars, present),
        "present": present,
        "refs": np.round(render(refs, 64) * 255).astype(np.uint8),
        "hash": outline_hash(tensors),
    }


def process_file(job):
    """Worker: read one file; one result per face, kept or dropped with a reason."""
    path, max_commands, chars = job
    results = []
    try:
        faces = open_font(path)
    except GlyphError as e:
        return [{"status": "dropped", "reason": e.reason, "path": path, "message": str(e)}]
    except Exception as e:  # never stop the build
        return [{"status": "dropped", "reason": "corrupt", "path": path, "message": repr(e)}]
    for face in faces:
        try:
            tensors, present = face_tensors(face, max_commands, chars)
            letters = tensors[:len(LETTERS)]
            if not any((t.types == CURVE).any() for t in letters):
                raise GlyphError("no-curves", "no curve in any letter (pixel or segment font)")
            if is_unicase(letters):
                raise GlyphError("unicase", "upper and lower case are drawn alike")
            results.append(_kept(face, path, tensors, present, chars))
        except GlyphError as e:
            results.append({"status": "dropped", "reason": e.reason, "path": path,
                            "face": face.index, "message": str(e)})
        except Exception as e:
            results.append({"status": "dropped", "reason": "corrupt", "path": path,
                            "face": face.index, "message": repr(e)})
    return results


def render_font(job):
    """Worker: the images of one font from its tensors, uint8 coverage (blank where missing)."""
    types, args, pos, size = job
    paths = [path_data(GlyphTensor(types[i], args[i], pos[i])) for i in range(len(types))]
    return np.round(render(paths, size) * 255).astype(np.uint8)


def _timed_process(job):
    t = time.time()
    try:
        fmt = {"sfnt": "ttf/otf", "ttc": "ttc", "type1": "type1"}[sniff_format(job[0])]
    except GlyphError:
        fmt = "not-a-font"
    if job[0].lower().endswith((".woff", ".woff2")) and fmt == "ttf/otf":
        fmt = "woff"
    res = process_file(job)
    return fmt, time.time() - t, res


# -------------------------------------------------------------------------- building

_STYLE_WORDS = re.compile(
    r"\b(thin|hairline|extra ?light|ultra ?light|light|book|regular|medium|semi ?bold|demi ?bold|"
    r"demi|bold|extra ?bold|ultra ?bold|heavy|black|italic|oblique|slanted|condensed|"
    r"semi ?condensed|extended|expanded|narrow|wide|display|caption|text|\d+pt)\b")


def family_key(family: str) -> str:
    """The family a face belongs to for splitting: name without weight/width/slope words, so
    that e.g. 'Foo Condensed' and 'Foo' land on the same side."""
    key = _STYLE_WORDS.sub(" ", family.lower())
    return " ".join(key.split()) or family.lower()


def split_of(family: str) -> str:
    bucket = int(hashlib.sha1(family_key(family).encode()).hexdigest(), 16) % 100
    return "test" if bucket < TEST_PERCENT else "train"


def _name_key(meta: dict) -> str:
    return " ".join((meta.get("full_name") or "").lower().replace("-", " ").split())


def _read_all(files, max_commands, chars, pool, progress):
    by_format, seconds = Counter(), Counter()
    results = []
    jobs = [(p, max_commands, chars) for p in files]
    mapper = pool.imap_unordered(_timed_process, jobs, chunksize=2) if pool else map(_timed_process, jobs)
    for fmt, secs, res in tqdm(mapper, total=len(jobs), desc="reading fonts", disable=not progress,
                               unit="file", file=sys.stderr):
        by_format[fmt] += 1
        seconds[fmt] += secs
        results.extend(res)
    results.sort(key=lambda r: (r["path"], r.get("face", 0)))
    return results, by_format, seconds


def deduplicate(results, origins: dict) -> tuple[list, Counter, dict]:
    """Kept fonts without duplicates: the same outlines seen before, or a Google Fonts font
    whose full name a Debian font already has (Debian's are read first)."""
    dropped, examples, kept = Counter(), {}, []
    hashes, debian_names = {}, set()
    order = sorted(results, key=lambda r: (origins.get(r["path"], {}).get("source") == "fontsource",
                                           r["path"], r.get("face", 0)))
    for r in order:
        if r["status"] == "kept":
            source = origins.get(r["path"], {}).get("source", "other")
            name = _name_key(r["meta"])
            if r["hash"] in hashes:
                r = {"status": "dropped", "reason": "duplicate", "path": r["path"],
                     "message": f"same outlines as {hashes[r['hash']]}"}
            elif source == "fontsource" and name in debian_names:
                r = {"status": "dropped", "reason": "duplicate", "path": r["path"],
                     "message": f"Debian already ships {r['meta'].get('full_name')}"}
            else:
                hashes[r["hash"]] = r["path"]
                if source != "fontsource":
                    debian_names.add(name)
                kept.append(r)
                continue
        dropped[r["reason"]] += 1
        examples.setdefault(r["reason"], r["message"])
    kept.sort(key=lambda r: (r["path"], r.get("face", 0)))
    return kept, dropped, examples


def assign_splits(kept: list) -> tuple[dict, dict]:
    """Train/test by family and twins: each group (a family and its twins) goes to the side
    its smallest family key hashes to. Returns the splits and the twin report."""
    keys = [family_key(r["meta"]["family"] or r["meta"]["full_name"]) for r in kept]
    pairs = twins.twin_pairs(np.stack([r["refs"] for r in kept])) if kept else []
    group = twins.groups(keys, pairs)
    first_key = {}
    for g, k in zip(group, keys):
        first_key[g] = min(first_key.get(g, k), k)
    sides = [split_of(first_key[g]) for g in group]
    by_family = [split_of(k) for k in keys]
    splits = {"train": [], "test": []}
    for r, side in zip(kept, sides):
        splits[side].append(r)
    report = {"threshold_l1": twins.TWIN_L1, "twin_pairs": len(pairs),
              "fonts_with_a_twin": len({i for p in pairs for i in p[:2]}),
              "across_split": twins.across(pairs, sides),
              "across_split_by_family_alone": twins.across(pairs, by_family),
              "families_moved": len({k for k, a, b in zip(keys, sides, by_family) if a != b})}
    return splits, report


def coverage(kept: list, chars: str) -> dict:
    """Per character: the share of kept fonts that have it."""
    if not kept:
        return {}
    share = np.stack([r["present"] for r in kept]).mean(0)
    return {c: round(float(v), 4) for c, v in zip(chars, share)}


def _write_splits(out, splits, origins, image_size, pool, progress):
    entries = []
    for split, items in splits.items():
        for s0 in range(0, max(len(items), 1), SHARD_FONTS):
            chunk = items[s0:s0 + SHARD_FONTS]
            shard_dir = os.path.join(out, split, f"shard-{s0 // SHARD_FONTS:03d}")
            _write_shard(shard_dir, chunk, image_size, pool, progress, split)
            for j, r in enumerate(chunk):
                meta = dict(r["meta"])
                meta.update(origins.get(r["path"], {"source": "other"}))
                if meta.get("source") == "fontsource" and meta.get("attribution") and not meta.get("copyright"):
                    meta["copyright"] = meta["attribution"]
                e = licences.entry_from_meta(meta)
                meta.update(license_class=e["class"], license_origin=e["origin"], copyright=e["copyright"],
                            license_url=e["url"])
                meta.update(split=split, row=s0 + j, shard=os.path.relpath(shard_dir, out),
                            shard_row=j, lengths=r["lengths"].tolist(), hash=r["hash"],
                            missing="".join(c for c, ok in zip(r["chars"], r["present"]) if not ok))
                entries.append(meta)
    return entries


def build(folders, out: str, max_commands: int = DEFAULT_MAX_COMMANDS, image_size: int = 64,
          workers: int = 2, progress: bool = True, packages: str | None = None,
          fontsource: str | None = None, chars: str = FULL) -> dict:
    """Read the corpus, drop what does not fit, split it, write the dataset to ``out``;
    returns the build summary (also in ``index.json``)."""
    t0 = time.time()
    chars = check_charset(chars)
    origins = {p: {"source": "debian", "package": pkg} for p, pkg in package_files(packages).items()} if packages else {}
    only = set(origins) if packages else None
    if fontsource:
        fs = fontsource_files(fontsource)
        origins.update(fs)
        only = (only or set()) | set(fs) if only is not None else None
    files = scan(list(folders) + ([fontsource] if fontsource else []), only)
    pool = mp.get_context("fork").Pool(workers) if workers > 1 else None
    results, by_format, seconds = _read_all(files, max_commands, chars, pool, progress)
    kept, dropped, examples = deduplicate(results, origins)
    for r in kept:
        r["chars"] = chars
    splits, twin_report = assign_splits(kept)
    os.makedirs(out, exist_ok=True)
    entries = _write_splits(out, splits, origins, image_size, pool, progress)
    if pool:
        pool.close()
        pool.join()
    summary = {
        "scanned_files": len(files), "scanned_faces": len(results), "kept": len(kept),
        "dropped": {k: dropped.get(k, 0) for k in DROP_REASONS},
        "train": len(splits["train"]), "test": len(splits["test"]),
        "train_families": len({family_key(r["meta"]["family"]) for r in splits["train"]}),
        "test_families": len({family_key(r["meta"]["family"]) for r in splits["test"]}),
        "by_source": dict(Counter(origins.get(r["path"], {}).get("source", "other") for r in kept)),
        "families_by_source": {s: len({family_key(r["meta"]["family"]) for r in kept
                                       if origins.get(r["path"], {}).get("source", "other") == s})
                               for s in {origins.get(r["path"], {}).get("source", "other") for r in kept}},
        "coverage": coverage(kept, chars), "twins": twin_report,
        "licences": dict(Counter(e["license_class"] for e in entries)),
        "seconds": round(time.time() - t0, 1), "files_by_format": dict(by_format),
        "files_per_second_by_format": {k: round(by_format[k] / max(seconds[k], 1e-9), 2) for k in by_format},
        "drop_examples": examples,
    }
    index = {"version": VERSION, "max_commands": max_commands, "image_size": image_size, "chars": chars,
             "glyph_names": [glyph_name(c) for c in chars], "summary": summary,
             "arg_stats": _argument_stats(splits["train"] or splits["test"]), "fonts": entries}
    with open(os.path.join(out, "index.json"), "w") as f:
        json.dump(index, f)
    return summary


def _write_shard(shard_dir, chunk, image_size, pool, progress, split):
    os.makedirs(shard_dir, exist_ok=True)
    n = len(chunk)
    c, rows = chunk[0]["types"].shape if chunk else (len(LETTERS), DEFAULT_MAX_COMMANDS + 1)
    arrays = {
        "types": np.full((n, c, rows), END, np.int8),
        "args": np.zeros((n, c, rows, 6), np.float32),
        "pos": np.zeros((n, c, rows, 2), np.float32),
        "lengths": np.zeros((n, c), np.int16),
        "advance": np.zeros((n, c), np.float32),
        "present": np.zeros((n, c), bool),
    }
    for j, r in enumerate(chunk):
        for k in arrays:
            arrays[k][j] = r[k]
    for k, a in arrays.items():
        np.save(os.path.join(shard_dir, f"{k}.npy"), a)
    images = np.lib.format.open_memmap(os.path.join(shard_dir, "images.npy"), mode="w+",
                                       dtype=np.uint8, shape=(n, c, image_size, image_size))
    jobs = [(r["types"], r["args"], r["pos"], image_size) for r in chunk]
    mapper = pool.imap(render_font, jobs, chunksize=4) if pool else map(render_font, jobs)
    for j, img in enumerate(tqdm(mapper, total=n, desc=f"rendering {split}", disable=not progress,
                                 unit="font", file=sys.stderr)):
        images[j] = img
    images.flush()
    del images


def _argument_stats(items) -> dict:
    """Per-dimension mean/std of the used relative arguments (move/line: x, y; curve: all
    six) of the present glyphs, for normalisation."""
    if not items:
        return {"mean": [0.0] * 6, "std": [1.0] * 6}
    args = np.concatenate([r["args"][r["present"]].reshape(-1, 6) for r in items])
    types = np.concatenate([r["types"][r["present"]].reshape(-1) for r in items])
    used = np.zeros_like(args, dtype=bool)
    used[types != END, 4:] = True
    used[types == CURVE, :4] = True
    mean = [float(args[used[:, d], d].mean()) if used[:, d].any() else 0.0 for d in range(6)]
    std = [float(args[used[:, d], d].std()) if used[:, d].any() else 1.0 for d in range(6)]
    return {"mean": mean, "std": [max(s, 1e-6) for s in std]}


# ------------------------------------------------------------------------ reporting


def licence_counts(fonts: list) -> dict:
    """Fonts per licence class (``model.data.licences``) of an index's font entries (classified
    here where an index made before the classes holds none)."""
    return dict(Counter(f.get("license_class") or licences.entry_from_meta(f)["class"] for f in fonts))


def format_summary(s: dict, fonts: list | None = None) -> str:
    """The build summary as the lines ``python -m model.data stats`` prints (``fonts``: the
    index's font entries, for the licence counts of an index made before they were summed)."""
    lines = [
        f"scanned   {s['scanned_files']} files, {s['scanned_faces']} faces",
        f"kept      {s['kept']}  (train {s['train']} fonts / {s.get('train_families', '?')} families, "
        f"test {s['test']} fonts / {s.get('test_families', '?')} families)",
        "dropped   " + ", ".join(f"{k} {v}" for k, v in s["dropped"].items()),
        f"seconds   {s['seconds']}",
    ]
    if s.get("by_source"):
        fams = s.get("families_by_source", {})
        lines.append("by source " + ", ".join(f"{k}: {v} fonts / {fams.get(k, '?')} families"
                                              for k, v in sorted(s["by_source"].items())))
    if s.get("coverage"):
        cov = s["coverage"]
        extra = {c: v for c, v in cov.items() if c not in LETTERS}
        if extra:
            lines.append("coverage  " + " ".join(f"{c}:{100 * v:.0f}%" for c, v in extra.items())
                         + f"  (letters 100%, {len(cov)} characters)")
    counts = s.get("licences") or (licence_counts(fonts) if fonts else None)
    if counts:
        lines.append("licences  " + ", ".join(f"{k} {counts[k]}" for k in licences.CLASSES if counts.get(k)) +
                     f"  (borrowed by default: {', '.join(sorted(licences.OFL_COMPATIBLE))})")
    if s.get("twins"):
        t = s["twins"]
        lines.append(f"twins     {t['twin_pairs']} pairs within L1 {t['threshold_l1']} "
                     f"({t['fonts_with_a_twin']} fonts); across the split {t['across_split']} "
                     f"(by family alone {t['across_split_by_family_alone']}; {t['families_moved']} "
                     "families moved to their twins' side)")
    if s.get("files_by_format"):
        lines.append("by format " + ", ".join(
            f"{k}: {v} files at {s['files_per_second_by_format'].get(k, 0)} files/s per worker"
            for k, v in sorted(s["files_by_format"].items())))
    return "\n".join(lines)


def export_svg(font_path: str, out: str, face: int = 0, max_commands: int = DEFAULT_MAX_COMMANDS,
               chars: str = FULL) -> dict:
    """The glyphs of a font as the model sees them (decoded from the tensor), written as
    the output contract's folder (``svg/`` and ``summary.json``); glyphs the font lacks are
    left out."""
    t0 = time.time()
    faces = open_font(font_path)
    if not 0 <= face < len(faces):
        raise GlyphError("unreadable", f"{font_path}: has {len(faces)} face(s), no face {face}")
    tensors, present = face_tensors(faces[face], max_commands, chars)
    os.makedirs(os.path.join(out, "svg"), exist_ok=True)
    glyphs = {}
    for c, t, ok in zip(chars, tensors, present):
        if ok:
            rel = f"svg/{svg_filename(c)}"
            with open(os.path.join(out, rel), "w") as f:
                f.write(svg_document(path_data(t)))
            glyphs[c] = rel
    summary = {
        "glyphs": glyphs,
        "raw": dict(glyphs),  # nothing is generated: the raw glyph is the glyph itself
        "references": list(glyphs),
        "seconds": {"encode": round(time.time() - t0, 3), "decode": 0.0, "refine": 0.0,
                    "total": round(time.time() - t0, 3)},
        "checkpoint": None,
        "source": {"font": os.path.abspath(font_path), "face": face,
                   "full_name": faces[face].metadata.get("full_name")},
        "commands": {c: t.length for c, t, ok in zip(chars, tensors, present) if ok},
    }
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return summary
