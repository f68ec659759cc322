"""The font corpus as a dataset: building it from font folders, reading it back.

    python -m model.data build --fonts DIR [DIR ...] --out DIR [--max-commands 50]
                               [--image-size 64] [--workers 2]
    python -m model.data stats DIR
    python -m model.data export-svg FONT --out DIR [--face N]

A dataset folder holds ``index.json`` (per font: where it came from, its names and
metadata, its split and row; the build summary; argument statistics) and, per split,
shards of at most ``SHARD_FONTS`` fonts as plain ``.npy`` arrays that ``np.load(...,
mmap_mode='r')`` maps without reading:

    types   int8    (n, 52, T+1)      command types (MOVE, LINE, CURVE, END)
    args    float32 (n, 52, T+1, 6)   relative arguments
    pos     float32 (n, 52, T+1, 2)   absolute end points
    lengths int16   (n, 52)           commands per glyph
    advance float32 (n, 52)           advance widths in em
    images  uint8   (n, 52, S, S)     coverage · 255 at the image size
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import sys
import time
from collections import Counter
from dataclasses import dataclass

import numpy as np

from model.outline.fonts import FONT_EXTENSIONS, open_font
from model.outline.glyph import (CHARS, CURVE, DEFAULT_MAX_COMMANDS, END, N_CHARS, GlyphError, GlyphTensor,
                    command_count, encode, path_data, render, svg_document, svg_filename)

SHARD_FONTS = 1024
TEST_PERCENT = 10
DROP_REASONS = ("unreadable", "corrupt", "symbol-cmap", "missing-letters", "empty-glyph",
                "too-many-commands", "unicase", "no-curves", "duplicate")


# ------------------------------------------------------------------------- one file


def package_files(list_file: str) -> set[str]:
    """Real paths of the files the Debian packages named in ``list_file`` installed."""
    import subprocess

    names = [n for n in open(list_file).read().split() if not n.startswith("#")]
    out = subprocess.run(["dpkg", "-L", *names], capture_output=True, text=True).stdout
    return {os.path.realpath(p) for p in out.splitlines() if p.lower().endswith(FONT_EXTENSIONS)}


def scan(folders, only: set[str] | None = None) -> list[str]:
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
    h = hashlib.sha1()
    for t in tensors:
        n = t.length
        h.update(t.types[:n].tobytes())
        h.update(np.round(t.pos[:n].astype(np.float64) * 2e4).astype(np.int64).tobytes())
        h.update(np.round(t.args[:n, :4].astype(np.float64) * 2e4).astype(np.int64).tobytes())
    return h.hexdigest()


def face_tensors(face, max_commands: int) -> list[GlyphTensor]:
    """The 52 letters of a face as tensors, or GlyphError with the first reason that fails."""
    missing = face.missing()
    if missing:
        raise GlyphError("missing-letters", f"{os.path.basename(face.path)}: missing {''.join(missing)}")
    outlines = [face.outline(c) for c in CHARS]
    counts = [command_count(o) for o in outlines]
    if max(counts) > max_commands:
        worst = CHARS[int(np.argmax(counts))]
        raise GlyphError("too-many-commands", f"'{worst}' needs {max(counts)} commands (limit {max_commands})")
    return [encode(o, max_commands) for o in outlines]


def process_file(job):
    """Worker: read one file; one result per face, kept or dropped with a reason."""
    path, max_commands = job
    results = []
    try:
        faces = open_font(path)
    except GlyphError as e:
        return [{"status": "dropped", "reason": e.reason, "path": path, "message": str(e)}]
    except Exception as e:  # never stop the build
        return [{"status": "dropped", "reason": "corrupt", "path": path, "message": repr(e)}]
    for face in faces:
        try:
            tensors = face_tensors(face, max_commands)
            if not any((t.types == CURVE).any() for t in tensors):
                raise GlyphError("no-curves", "no curve in any letter (pixel or segment font)")
            if is_unicase(tensors):
                raise GlyphError("unicase", "upper and lower case are drawn alike")
            results.append({
                "status": "kept",
                "path": path,
                "face": face.index,
                "meta": face.metadata,
                "types": np.stack([t.types for t in tensors]),
                "args": np.stack([t.args for t in tensors]),
                "pos": np.stack([t.pos for t in tensors]),
                "lengths": np.array([t.length for t in tensors], np.int16),
                "advance": np.array([face.advance(c) for c in CHARS], np.float32),
                "hash": outline_hash(tensors),
            })
        except GlyphError as e:
            results.append({"status": "dropped", "reason": e.reason, "path": path,
                            "face": face.index, "message": str(e)})
        except Exception as e:
            results.append({"status": "dropped", "reason": "corrupt", "path": path,
                            "face": face.index, "message": repr(e)})
    return results


def render_font(job):
    """Worker: the 52 images of one font from its tensors, uint8 coverage."""
    types, args, pos, size = job
    paths = [path_data(GlyphTensor(types[i], args[i], pos[i])) for i in range(N_CHARS)]
    return np.round(render(paths, size) * 255).astype(np.uint8)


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


def _pool(workers):
    import multiprocessing as mp

    return mp.get_context("fork").Pool(workers) if workers > 1 else None


def build(folders, out: str, max_commands: int = DEFAULT_MAX_COMMANDS, image_size: int = 64,
          workers: int = 2, progress: bool = True, packages: str | None = None) -> dict:
    from tqdm import tqdm

    t0 = time.time()
    files = scan(folders, package_files(packages) if packages else None)
    by_format = Counter()
    seconds_by_format = Counter()
    results = []
    pool = _pool(workers)
    jobs = [(p, max_commands) for p in files]
    mapper = pool.imap_unordered(_timed_process, jobs, chunksize=2) if pool else map(_timed_process, jobs)
    for fmt, secs, res in tqdm(mapper, total=len(jobs), desc="reading fonts", disable=not progress,
                               unit="file", file=sys.stderr):
        by_format[fmt] += 1
        seconds_by_format[fmt] += secs
        results.extend(res)
    results.sort(key=lambda r: (r["path"], r.get("face", 0)))

    dropped = Counter()
    drop_examples = {}
    kept, seen = [], {}
    faces_seen = 0
    for r in results:
        faces_seen += 1
        if r["status"] == "kept":
            if r["hash"] in seen:
                r = {"status": "dropped", "reason": "duplicate", "path": r["path"],
                     "message": f"same outlines as {seen[r['hash']]}"}
            else:
                seen[r["hash"]] = r["path"]
                kept.append(r)
                continue
        dropped[r["reason"]] += 1
        drop_examples.setdefault(r["reason"], r["message"])

    splits = {"train": [], "test": []}
    for r in kept:
        splits[split_of(r["meta"]["family"] or r["meta"]["full_name"])].append(r)

    os.makedirs(out, exist_ok=True)
    index_fonts = []
    for split, items in splits.items():
        for s0 in range(0, max(len(items), 1), SHARD_FONTS):
            chunk = items[s0:s0 + SHARD_FONTS]
            shard_dir = os.path.join(out, split, f"shard-{s0 // SHARD_FONTS:03d}")
            _write_shard(shard_dir, chunk, image_size, pool, progress, split)
            for j, r in enumerate(chunk):
                meta = dict(r["meta"])
                meta.update(split=split, row=s0 + j, shard=os.path.relpath(shard_dir, out),
                            shard_row=j, lengths=r["lengths"].tolist(), hash=r["hash"])
                index_fonts.append(meta)
    if pool:
        pool.close()
        pool.join()

    stats = _argument_stats(splits["train"] or splits["test"])
    summary = {
        "scanned_files": len(files),
        "scanned_faces": faces_seen,
        "kept": len(kept),
        "dropped": {k: dropped.get(k, 0) for k in DROP_REASONS},
        "train": len(splits["train"]),
        "test": len(splits["test"]),
        "train_families": len({family_key(r["meta"]["family"]) for r in splits["train"]}),
        "test_families": len({family_key(r["meta"]["family"]) for r in splits["test"]}),
        "seconds": round(time.time() - t0, 1),
        "files_by_format": dict(by_format),
        "files_per_second_by_format": {k: round(by_format[k] / max(seconds_by_format[k], 1e-9), 2)
                                       for k in by_format},
        "drop_examples": drop_examples,
    }
    index = {"version": 1, "max_commands": max_commands, "image_size": image_size,
             "chars": CHARS, "summary": summary, "arg_stats": stats, "fonts": index_fonts}
    with open(os.path.join(out, "index.json"), "w") as f:
        json.dump(index, f)
    return summary


def _timed_process(job):
    t = time.time()
    try:
        from model.outline.fonts import sniff_format

        fmt = sniff_format(job[0])
        fmt = {"sfnt": "ttf/otf", "ttc": "ttc", "type1": "type1"}[fmt]
    except GlyphError:
        fmt = "not-a-font"
    res = process_file(job)
    return fmt, time.time() - t, res


def _write_shard(shard_dir, chunk, image_size, pool, progress, split):
    from tqdm import tqdm

    os.makedirs(shard_dir, exist_ok=True)
    n = len(chunk)
    rows = chunk[0]["types"].shape[1] if chunk else DEFAULT_MAX_COMMANDS + 1
    arrays = {
        "types": np.full((n, N_CHARS, rows), END, np.int8),
        "args": np.zeros((n, N_CHARS, rows, 6), np.float32),
        "pos": np.zeros((n, N_CHARS, rows, 2), np.float32),
        "lengths": np.zeros((n, N_CHARS), np.int16),
        "advance": np.zeros((n, N_CHARS), np.float32),
    }
    for j, r in enumerate(chunk):
        for k in arrays:
            arrays[k][j] = r[k]
    for k, a in arrays.items():
        np.save(os.path.join(shard_dir, f"{k}.npy"), a)
    images = np.lib.format.open_memmap(os.path.join(shard_dir, "images.npy"), mode="w+",
                                       dtype=np.uint8, shape=(n, N_CHARS, image_size, image_size))
    jobs = [(r["types"], r["args"], r["pos"], image_size) for r in chunk]
    mapper = pool.imap(render_font, jobs, chunksize=4) if pool else map(render_font, jobs)
    for j, img in enumerate(tqdm(mapper, total=n, desc=f"rendering {split}", disable=not progress,
                                 unit="font", file=sys.stderr)):
        images[j] = img
    images.flush()
    del images


def _argument_stats(items) -> dict:
    """Per-dimension mean/std of the used relative arguments (move/line: x, y; curve: all
    six), for normalisation."""
    if not items:
        return {"mean": [0.0] * 6, "std": [1.0] * 6}
    args = np.concatenate([r["args"].reshape(-1, 6) for r in items])
    types = np.concatenate([r["types"].reshape(-1) for r in items])
    used = np.zeros_like(args, dtype=bool)
    used[types != END, 4:] = True
    used[types == CURVE, :4] = True
    mean = [float(args[used[:, d], d].mean()) if used[:, d].any() else 0.0 for d in range(6)]
    std = [float(args[used[:, d], d].std()) if used[:, d].any() else 1.0 for d in range(6)]
    return {"mean": mean, "std": [max(s, 1e-6) for s in std]}


# --------------------------------------------------------------------------- reading


@dataclass
class Split:
    """One split of a dataset, memory-mapped; arrays concatenated lazily per shard."""

    root: str
    name: str
    fonts: list  # index entries of this split, ordered by row
    shards: list  # list of dicts of memory-mapped arrays

    def __len__(self):
        return len(self.fonts)

    def locate(self, row: int):
        entry = self.fonts[row]
        return self.shards[int(entry["shard"].rsplit("-", 1)[1])], entry["shard_row"]

    def get(self, key: str, row: int):
        shard, j = self.locate(row)
        return shard[key][j]


def load_index(root: str) -> dict:
    path = os.path.join(root, "index.json")
    if not os.path.exists(path):
        raise FileNotFoundError(f"{root}: no index.json (not a dataset folder; build one with "
                                "'python -m model.data build')")
    with open(path) as f:
        return json.load(f)


def load_split(root: str, name: str) -> Split:
    index = load_index(root)
    fonts = sorted((f for f in index["fonts"] if f["split"] == name), key=lambda f: f["row"])
    shard_dirs = sorted({f["shard"] for f in fonts})
    shards = []
    for d in shard_dirs:
        full = os.path.join(root, d)
        shards.append({k: np.load(os.path.join(full, f"{k}.npy"), mmap_mode="r")
                       for k in ("types", "args", "pos", "lengths", "advance", "images")})
    return Split(root, name, fonts, shards)


# ------------------------------------------------------------------------------ CLI


def format_summary(s: dict) -> str:
    lines = [
        f"scanned   {s['scanned_files']} files, {s['scanned_faces']} faces",
        f"kept      {s['kept']}  (train {s['train']} fonts / {s.get('train_families', '?')} families, "
        f"test {s['test']} fonts / {s.get('test_families', '?')} families)",
        "dropped   " + ", ".join(f"{k} {v}" for k, v in s["dropped"].items()),
        f"seconds   {s['seconds']}",
    ]
    if s.get("files_by_format"):
        lines.append("by format " + ", ".join(
            f"{k}: {v} files at {s['files_per_second_by_format'].get(k, 0)} files/s per worker"
            for k, v in sorted(s["files_by_format"].items())))
    return "\n".join(lines)


def export_svg(font_path: str, out: str, face: int = 0, max_commands: int = DEFAULT_MAX_COMMANDS) -> dict:
    """The 52 letters of a font as the model sees them (decoded from the tensor), written as
    the output contract's folder (``svg/`` and ``summary.json``)."""
    t0 = time.time()
    faces = open_font(font_path)
    if not 0 <= face < len(faces):
        raise GlyphError("unreadable", f"{font_path}: has {len(faces)} face(s), no face {face}")
    tensors = face_tensors(faces[face], max_commands)
    os.makedirs(os.path.join(out, "svg"), exist_ok=True)
    glyphs = {}
    for c, t in zip(CHARS, tensors):
        rel = f"svg/{svg_filename(c)}"
        with open(os.path.join(out, rel), "w") as f:
            f.write(svg_document(path_data(t)))
        glyphs[c] = rel
    summary = {
        "glyphs": glyphs,
        "raw": dict(glyphs),  # nothing is generated: the raw glyph is the glyph itself
        "references": list(CHARS),
        "seconds": {"encode": round(time.time() - t0, 3), "decode": 0.0, "refine": 0.0,
                    "total": round(time.time() - t0, 3)},
        "checkpoint": None,
        "source": {"font": os.path.abspath(font_path), "face": face,
                   "full_name": faces[face].metadata.get("full_name")},
        "commands": {c: t.length for c, t in zip(CHARS, tensors)},
    }
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    return summary


def main(argv=None):
    p = argparse.ArgumentParser(prog="python -m model.data", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    b = sub.add_parser("build", help="build a dataset from font folders")
    b.add_argument("--fonts", nargs="+", required=True)
    b.add_argument("--out", required=True)
    b.add_argument("--max-commands", type=int, default=DEFAULT_MAX_COMMANDS)
    b.add_argument("--image-size", type=int, default=64)
    b.add_argument("--workers", type=int, default=2)
    b.add_argument("--packages", help="keep only files installed by the Debian packages listed in this file")
    s = sub.add_parser("stats", help="print a dataset's build summary")
    s.add_argument("dir")
    e = sub.add_parser("export-svg", help="write a font's 52 letters as the model sees them")
    e.add_argument("font")
    e.add_argument("--out", required=True)
    e.add_argument("--face", type=int, default=0)
    e.add_argument("--max-commands", type=int, default=DEFAULT_MAX_COMMANDS)
    a = p.parse_args(argv)
    try:
        if a.cmd == "build":
            missing = [d for d in a.fonts if not os.path.isdir(d)]
            if missing:
                raise GlyphError("unreadable", f"not a folder: {', '.join(missing)}")
            print(format_summary(build(a.fonts, a.out, a.max_commands, a.image_size, a.workers,
                                         packages=a.packages)))
        elif a.cmd == "stats":
            print(format_summary(load_index(a.dir)["summary"]))
        else:
            s = export_svg(a.font, a.out, a.face, a.max_commands)
            print(f"wrote {len(s['glyphs'])} glyphs of {s['source']['full_name']} to {a.out}")
    except (GlyphError, FileNotFoundError) as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
