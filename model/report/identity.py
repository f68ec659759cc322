"""Whose font is it? The visual font search of issue 28, item 1 (measuring identity).

L1 to the truth hides what the generated fonts are: glyph for glyph the single nearest
training font, refined a little. This module asks the question a person looking at them asks:
render the output's 48 non-reference letters (the 52 letters less A B a b) at 64² and rank the
product's whole training library (every font of the nearest-font asset, in the style map's
order) and the true font by mean L1 to them. The true font's rank is 1 when the output is
identified as the font it was made to be; the retrieval baseline (the most similar training
font as it is) is a library font, at distance 0 from itself, so the truth cannot rank first
unless it draws the same letters.

- ``LibraryImages``: the library's 48 letters at 64² (uint8, 4,403 fonts: 0.87 GB), rendered once
  (``render``) and cached in an .npz (``cached``; ``load`` refuses a file made from another
  asset: its key holds the fonts' count, names and rows and a digest of their outlines);
  ``distances(images)`` the mean L1 of every library font to 48 images, in chunks (``CHUNK``
  fonts at a time: |a − b| = a + b − 2 min(a, b) on uint8, no wider temporaries);
- ``Truth``: a target's own letters (64² images, ink, traits) measured once;
- ``identify(library, output, truth)``: one output against its truth → rank, identified, the
  distance to the nearest library font and its name, the distance to the truth, the weight
  drift (mean over letters of |log(ink of the output's letter / ink of the truth's)|, ink = the
  coverage sum at 64²) and per trait of ``model.outline.traits`` |output − truth|;
- ``summarize(rows)`` (identified count and share, median rank, means) and ``markdown``
  (the table of a report: one row per source).

The functions take outlines (a dict char → outline, or a list in ``LETTERS`` order) and arrays,
so the evaluation (``model.report.evaluate``) and the unseen-font report (``model.report.unseen``)
both call them.
"""
from __future__ import annotations

import hashlib
import json
import os
import sys
import time
import zipfile
from dataclasses import dataclass

import numpy as np

from model.outline import traits as T
from model.outline.charset import LETTERS as ALL_LETTERS
from model.outline.glyph import render_outlines

REFERENCES = "ABab"
LETTERS = "".join(c for c in ALL_LETTERS if c not in REFERENCES)  # the 48 letters compared
SIZE = 64
CHUNK = 256  # library fonts compared at a time (256 × 48 × 64² bytes = 50 MB per temporary)
RENDER_FONTS = 64  # library fonts rendered per sheet
FORMAT = 1  # the cache's layout
TWIN = 0.01  # mean L1 of the 48 letters at 64²: two fonts closer than this are one design (a twin)


class StaleCache(ValueError):
    """A cache file made from other fonts, letters or size than the library asked for."""


def letter_images(glyphs, chars: str = LETTERS, size: int = SIZE) -> np.ndarray:
    """Outlines (a dict char → outline, or a list in ``chars`` order; [] or missing: nothing drawn)
    → (len(chars), size, size) uint8 coverage (ink = 255)."""
    if isinstance(glyphs, dict):
        glyphs = [glyphs.get(c) or [] for c in chars]
    if len(glyphs) != len(chars):
        raise ValueError(f"{len(glyphs)} glyphs for {len(chars)} letters")
    return to_uint8(render_outlines([g or [] for g in glyphs], size))


def to_uint8(coverage: np.ndarray) -> np.ndarray:
    return np.round(np.clip(coverage, 0, 1) * 255).astype(np.uint8)


def ink(images: np.ndarray) -> np.ndarray:
    """Per image the coverage sum (pixels of ink) of uint8 images."""
    return images.reshape(len(images), -1).sum(1, dtype=np.int64) / 255.0


def weight_drift(output: np.ndarray, truth: np.ndarray) -> float:
    """Mean over letters of |log(ink of the output's / ink of the truth's)| (uint8 images); letters
    the truth does not ink are left out, an output letter with less than a pixel of ink counts one."""
    a, b = ink(output), ink(truth)
    keep = b > 0
    if not keep.any():
        return float("nan")
    return float(np.mean(np.abs(np.log(np.maximum(a[keep], 1.0) / np.maximum(b[keep], 1.0)))))


def mean_l1(a: np.ndarray, b: np.ndarray) -> float:
    """Mean L1 in coverage units (0…1) of two uint8 image stacks."""
    return float(np.abs(a.astype(np.int16) - b.astype(np.int16)).mean() / 255.0)


# ------------------------------------------------------------------------------ the library


def _digest(*arrays) -> str:
    h = hashlib.sha1()
    for a in arrays:
        a = np.ascontiguousarray(a)
        h.update(str((a.dtype.str, a.shape)).encode())
        h.update(a.tobytes())
    return h.hexdigest()


def library_fonts(library) -> tuple[list, list]:
    """The library's fonts in ranking order → (dataset rows, full names): the style map's order
    where there is one, else the outline asset's."""
    outlines = library.outlines
    if library.style_map is not None:
        n = len(library.style_map)
        return [library.row(i) for i in range(n)], [library.name(i) for i in range(n)]
    rows = sorted(outlines.row_index, key=outlines.row_index.get)
    return rows, [outlines.names[outlines.row_index[r]] for r in rows]


def library_key(library, chars: str = LETTERS, size: int = SIZE) -> dict:
    """What a cache of ``library``'s renderings must have been made from: the fonts' count, a
    digest of their rows and names, of the outline asset's commands and points, the letters and
    the size."""
    rows, names = library_fonts(library)
    o = library.outlines
    return {"format": FORMAT, "fonts": len(rows), "chars": chars, "size": int(size),
            "names": hashlib.sha1(json.dumps([rows, names]).encode()).hexdigest(),
            "outlines": _digest(o.types, o.cmd_start, o.points, o.present)}


def default_cache(key: dict) -> str:
    """Where a library's renderings are cached when no path is given: the user's cache folder,
    the file named by the key's digest."""
    root = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    tag = hashlib.sha1(json.dumps(key, sort_keys=True).encode()).hexdigest()[:16]
    return os.path.join(root, "dvf", f"identity{key['size']}-{key['fonts']}-{tag}.npz")


class LibraryImages:
    """Every library font's letters at ``size``², uint8 (fonts, letters, size, size)."""

    def __init__(self, images: np.ndarray, rows: list, names: list, key: dict):
        self.images = images
        self.rows = [int(r) for r in rows]
        self.names = [str(n) for n in names]
        self.key = key
        self.chars = key["chars"]
        self.size = int(key["size"])
        self._sums = images.reshape(len(images), -1).sum(1, dtype=np.int64)
        self._index = {r: i for i, r in enumerate(self.rows)}
        self.seconds = 0.0  # what making or loading it took
        self.built = False  # whether it was rendered (not loaded)

    def __len__(self):
        return len(self.images)

    def index_of_row(self, row) -> int | None:
        """The library index of the font of dataset row ``row`` (None: not in the library)."""
        return None if row is None else self._index.get(int(row))

    @classmethod
    def render(cls, library, chars: str = LETTERS, size: int = SIZE, progress: bool = False) -> "LibraryImages":
        """Render the library's letters (``RENDER_FONTS`` fonts per sheet)."""
        t0 = time.perf_counter()
        rows, names = library_fonts(library)
        out = library.outlines
        images = np.zeros((len(rows), len(chars), size, size), np.uint8)
        for s in range(0, len(rows), RENDER_FONTS):
            part = rows[s:s + RENDER_FONTS]
            glyphs = [out.outline(r, c) if out.has(r, c) else [] for r in part for c in chars]
            images[s:s + len(part)] = to_uint8(render_outlines(glyphs, size)).reshape(len(part), len(chars), size, size)
            if progress and (s // RENDER_FONTS) % 10 == 0:
                print(f"identity: rendered {s + len(part)} of {len(rows)} fonts", file=sys.stderr)
        lib = cls(images, rows, names, library_key(library, chars, size))
        lib.seconds, lib.built = time.perf_counter() - t0, True
        return lib

    def save(self, path: str) -> None:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        tmp = path + ".part.npz"
        np.savez_compressed(tmp, images=self.images, rows=np.asarray(self.rows, np.int64),
                            names=np.asarray(self.names, dtype=str), key=np.asarray(json.dumps(self.key, sort_keys=True)))
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str, key: dict) -> "LibraryImages":
        """A cache file, refused (``StaleCache``) unless it was made with ``key``."""
        t0 = time.perf_counter()
        with np.load(path, allow_pickle=False) as f:
            if "key" not in f.files:
                raise StaleCache(f"{path} is not a library cache")
            theirs = json.loads(str(f["key"]))
            if theirs != json.loads(json.dumps(key, sort_keys=True)):
                what = [k for k in sorted(set(key) | set(theirs)) if key.get(k) != theirs.get(k)]
                raise StaleCache(f"{path} was made from another library ({', '.join(what)} differ)")
            images = f["images"]
            lib = cls(images, f["rows"].tolist(), f["names"].tolist(), theirs)
        if images.shape != (key["fonts"], len(key["chars"]), key["size"], key["size"]) or images.dtype != np.uint8:
            raise StaleCache(f"{path}: its images are {images.dtype} {images.shape}")
        lib.seconds = time.perf_counter() - t0
        return lib

    @classmethod
    def cached(cls, library, path: str | None = None, chars: str = LETTERS, size: int = SIZE,
               quiet: bool = False) -> "LibraryImages":
        """The library's renderings from ``path`` (default ``default_cache``) where it holds this
        library's, else rendered and saved there; says on stderr which and how long it took."""
        key = library_key(library, chars, size)
        path = path or default_cache(key)
        if os.path.exists(path):
            try:
                lib = cls.load(path, key)
                if not quiet:
                    print(f"identity: {len(lib)} fonts × {len(chars)} letters at {size}² loaded from {path} "
                          f"in {lib.seconds:.1f} s", file=sys.stderr)
                return lib
            except (StaleCache, OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as e:  # stale or damaged
                if not quiet:
                    print(f"identity: {e}; rendering it again", file=sys.stderr)
        lib = cls.render(library, chars, size, progress=not quiet)
        lib.save(path)
        if not quiet:
            print(f"identity: rendered {len(lib)} fonts × {len(chars)} letters at {size}² in {lib.seconds:.1f} s "
                  f"({lib.images.nbytes / 2 ** 20:.0f} MiB), cached at {path}", file=sys.stderr)
        return lib

    def distances(self, images: np.ndarray, chunk: int = CHUNK) -> np.ndarray:
        """Mean L1 (coverage units) of every library font's letters to ``images`` (letters, size, size)
        uint8, ``chunk`` fonts at a time."""
        q = np.ascontiguousarray(images, np.uint8).reshape(1, -1)
        if q.shape[1] != self.images[0].size:
            raise ValueError(f"images of {images.shape} against a library of {self.images.shape[1:]}")
        q_sum = int(q.sum(dtype=np.int64))
        common = np.empty(len(self), np.int64)
        flat = self.images.reshape(len(self), -1)
        for s in range(0, len(self), chunk):
            common[s:s + chunk] = np.minimum(flat[s:s + chunk], q).sum(1, dtype=np.int64)
        return (self._sums + q_sum - 2 * common) / (255.0 * q.shape[1])


# ----------------------------------------------------------------------------- one target


@dataclass
class Truth:
    """A target font's own letters, measured once: 64² images (uint8) and traits."""

    images: np.ndarray
    traits: dict
    row: int | None = None  # its dataset row where the library holds it itself (left out of the ranking)

    @classmethod
    def of(cls, outlines, chars: str = LETTERS, size: int = SIZE, row: int | None = None) -> "Truth":
        glyphs = _as_dict(outlines, chars)
        return cls(letter_images(glyphs, chars, size), T.measure(glyphs), row)


def _as_dict(glyphs, chars: str) -> dict:
    if isinstance(glyphs, dict):
        return {c: glyphs.get(c) or [] for c in chars}
    if len(glyphs) != len(chars):
        raise ValueError(f"{len(glyphs)} glyphs for {len(chars)} letters")
    return {c: g or [] for c, g in zip(chars, glyphs)}


def rank_of_truth(library_distances: np.ndarray, truth_distance: float, exclude: int | None = None) -> int:
    """The truth's rank among the library's fonts and itself by distance to the output: 1 + the
    library fonts strictly closer (a tie goes to the truth); ``exclude``: a library index left out."""
    d = np.asarray(library_distances, np.float64)
    closer = d < truth_distance - 1e-12
    if exclude is not None:
        closer[exclude] = False
    return 1 + int(closer.sum())


def identify(library: LibraryImages, output, truth, exclude_row: int | None = None) -> dict:
    """One output (outlines of ``library.chars``: a dict or a list in that order) against its truth
    (a ``Truth`` or its outlines) → rank, identified, distance to the truth and to the nearest
    library font (its index and name), weight drift, per-trait errors and the ranking's seconds.
    The library font of dataset row ``exclude_row`` (or ``truth.row``) is left out: the truth
    itself where the library holds it."""
    chars = library.chars
    truth = truth if isinstance(truth, Truth) else Truth.of(truth, chars, library.size, exclude_row)
    glyphs = _as_dict(output, chars)
    images = letter_images(glyphs, chars, library.size)
    t0 = time.perf_counter()
    d = library.distances(images)
    exclude = library.index_of_row(exclude_row if exclude_row is not None else truth.row)
    to_truth = mean_l1(images, truth.images)
    rank = rank_of_truth(d, to_truth, exclude)
    if exclude is not None:
        d = d.copy()
        d[exclude] = np.inf
    nearest = int(np.argmin(d))
    seconds = time.perf_counter() - t0
    errors = T.errors(T.measure(glyphs), truth.traits)
    return {"rank": rank, "identified": rank == 1, "distance_truth": to_truth,
            "distance_nearest": float(d[nearest]), "nearest": nearest, "nearest_font": library.names[nearest],
            "weight_drift": weight_drift(images, truth.images),
            "trait_errors": {k: (None if not np.isfinite(v) else float(v)) for k, v in errors.items()},
            "seconds": seconds}


# ---------------------------------------------------------------------------------- tables


def summarize(rows: list) -> dict:
    """``identify`` rows of one source over fonts → identified count and share, median rank, mean
    distances to the nearest training font and to the truth, mean weight drift, mean trait errors
    (over the fonts where both could be measured)."""
    if not rows:
        return {"fonts": 0}
    ranks = [r["rank"] for r in rows]
    errors = {}
    for k in T.TRAITS:
        v = [r["trait_errors"][k] for r in rows if r["trait_errors"].get(k) is not None]
        errors[k] = float(np.mean(v)) if v else None
    return {"fonts": len(rows), "identified": int(sum(r["identified"] for r in rows)),
            "identified_share": float(np.mean([r["identified"] for r in rows])),
            "median_rank": float(np.median(ranks)),
            "distance_nearest": float(np.mean([r["distance_nearest"] for r in rows])),
            "distance_truth": float(np.mean([r["distance_truth"] for r in rows])),
            "weight_drift": float(np.nanmean([r["weight_drift"] for r in rows])) if any(
                np.isfinite(r["weight_drift"]) for r in rows) else None,
            "trait_errors": errors}


TRAIT_HEADS = {"x_height": "x-height", "cap_height": "cap height", "stem": "stem", "thickness": "thickness",
               "contrast": "contrast", "slant": "slant °", "serif": "serif", "weight": "weight",
               "darkness": "darkness", "width": "width"}


def _num(v, fmt: str) -> str:
    return "–" if v is None or not np.isfinite(v) else format(v, fmt)


def markdown(tables: dict, names: dict | None = None, library_fonts: int | None = None, intro: bool = True) -> list:
    """The identity tables of a report: ``tables`` source → ``summarize`` result (``names``: how each
    source is called in the report; ``intro``: the paragraph that says what the numbers are)."""
    names = names or {}
    lib = f"the {library_fonts:,} training fonts" if library_fonts else "the training fonts"
    lines = ["", f"Identity (issue 28): the output's 48 letters (not A B a b) at 64², {lib} and the true font ranked "
             "by mean L1 to them; identified: the truth ranks first. Distances are mean L1 at 64²; weight drift: "
             "mean over letters of |log(ink / the truth's ink)|."] if intro else []
    lines += ["", "| source | identified | median rank of the truth | L1 to the nearest training font | L1 to the truth | "
              "weight drift |", "|---|---|---|---|---|---|"]
    for m, s in tables.items():
        if not s or not s.get("fonts"):
            continue
        lines.append(f"| {names.get(m, m)} | {s['identified']} of {s['fonts']} ({s['identified_share']:.0%}) | "
                     f"{s['median_rank']:g} | {s['distance_nearest']:.4f} | {s['distance_truth']:.4f} | "
                     f"{_num(s['weight_drift'], '.3f')} |")
    lines += ["", "Traits (`model/outline/traits.py`), mean |output − truth| over the fonts where both are measured "
              "(x-height, cap height, stem, thickness in em; slant in degrees; contrast, weight = stem / x-height, "
              "width = lowercase ink width / x-height and darkness = ink / its box are ratios; serif 0…1):", "",
              "| source | " + " | ".join(TRAIT_HEADS[k] for k in T.TRAITS) + " |",
              "|---|" + "---|" * len(T.TRAITS)]
    for m, s in tables.items():
        if not s or not s.get("fonts"):
            continue
        lines.append(f"| {names.get(m, m)} | " + " | ".join(
            _num(s["trait_errors"][k], ".2f" if k == "slant" else ".4f") for k in T.TRAITS) + " |")
    return lines
