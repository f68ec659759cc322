"""Which training fonts a design is closest to: by its references where there are any, by its
code where there are none (issue "closer to the target style than the most similar existing
font", item 1).

``Retrieval`` is a ranking of the style map's fonts, closest first, with the distance that
ranked them and what that distance is (``by``: "references" or "code"). It is made once per
generation and answers every "k nearest fonts" question of the pipeline: the nearest-font
candidates and the retrieved glyphs of the pool, the command budgets, the advance widths and
metrics, the letter check's structures, and the names in summary.json and the app.

``by_references``: the user's references, placed on the canvas as they were given, against
the same characters of training fonts (their outlines from the nearest-font asset) as mean L1
at 64² (``Settings.retrieval_size``). Rendering every training font's references for every request costs too
much (4,403 fonts × 4 letters: ~6 s), so the ``Settings.shortlist`` fonts nearest in code (the
encoder's μ of the same references) are rendered and ranked; a font that lacks one of the
reference characters counts that glyph as drawn empty. A font whose own A B a b are the
references ranks first with distance 0 (its code is the references' code).

With ``Settings.retrieval_among`` "library" every font is ranked by its references
(``library_distances``: each font's glyphs of a character are drawn once per process,
``Library.images``, ~1 s a character; after that a ranking costs ~0.1 s).

``by_code``: the style map's latent distance (interpolation and random fonts).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from model.outline.glyph import render_outlines
from model.synthesis.settings import DEFAULTS, Settings


@dataclass
class Retrieval:
    """Style-map indices, closest first, and their distances."""

    order: np.ndarray  # (n,) int
    distance: np.ndarray  # (n,) float: references' L1 at 64², or latent distance
    by: str  # "references" | "code"

    def nearest(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """The ``k`` closest fonts: (style-map indices, distances)."""
        return self.order[:k], self.distance[:k]

    def named(self, library, k: int = 3) -> list:
        """[(full name, distance)] of the ``k`` closest fonts."""
        return [(library.name(i), float(d)) for i, d in zip(*self.nearest(k))]


def by_code(library, z: np.ndarray, k: int = DEFAULTS.shortlist) -> Retrieval:
    """The ``k`` fonts nearest in code."""
    idx, d = library.nearest(z, k)
    return Retrieval(np.asarray(idx, int), np.asarray(d, np.float64), "code")


def reference_images(refs, size: int = DEFAULTS.retrieval_size) -> np.ndarray:
    """The references as placed on the canvas, (R, size, size)."""
    return render_outlines([refs.outlines[c] for c in refs.chars], size)


def reference_distances(library, idx, chars: list, images: np.ndarray) -> np.ndarray:
    """Mean L1 at the images' size of each font's glyphs of ``chars`` to ``images`` (one per
    character); a glyph a font lacks counts as an empty drawing."""
    size = images.shape[-1]
    rows = [library.row(i) for i in idx]
    todo = [(f, j) for f, row in enumerate(rows) for j, c in enumerate(chars) if library.has(row, c)]
    drawn = np.zeros((len(rows), len(chars), size, size), np.float32)
    if todo:
        rendered = render_outlines([library.glyph(rows[f], chars[j]) for f, j in todo], size)
        for (f, j), img in zip(todo, rendered):
            drawn[f, j] = img
    return np.abs(drawn - images[None]).mean((1, 2, 3))


def shortlist_of(library, z: np.ndarray, k: int, monospaced: bool = False,
                 min_monospaced: int = DEFAULTS.min_monospaced) -> np.ndarray:
    """The ``k`` fonts nearest in code; for a monospace design, the ``k`` nearest of the
    monospace fonts (where the map holds at least ``min_monospaced`` of them: their narrow
    letters i, l, I, j, r fill the cell with slabs and tails that a proportional font's do not)."""
    mono = library.monospaced() if monospaced else None
    if mono is not None and mono.sum() >= min_monospaced:
        return library.nearest(z, k, mono)[0]
    return library.nearest(z, k)[0]


def every_distance(library, chars: list, images: np.ndarray) -> tuple:
    """Every style-map font's mean L1 of its own glyphs of ``chars`` to ``images`` (a lacking
    glyph drawn empty; ``Library.images``, drawn once) → (distances, whether it lacks one)."""
    size = images.shape[-1]
    far = np.zeros(len(library.style_map.meta))
    lacking = np.zeros(len(far), bool)
    for c, mine in zip(chars, images):
        theirs = library.images(c, size).reshape(len(far), -1)
        far += np.abs(theirs.astype(np.float32) / 255.0 - mine.reshape(-1)[None]).mean(1)
        lacking |= ~theirs.any(1)
    return far / len(chars), lacking


def library_distances(library, chars: list, images: np.ndarray, monospaced: bool = False,
                      s: Settings = DEFAULTS) -> tuple:
    """The ``s.shortlist`` fonts of the whole library (of its monospace fonts for a monospace
    design, as ``shortlist_of``) nearest to ``images`` (``every_distance``) → (style-map
    indices, distances)."""
    far, _ = every_distance(library, chars, images)
    mono = library.monospaced() if monospaced else None
    if mono is not None and mono.sum() >= s.min_monospaced:
        far[~mono] = np.inf
    idx = np.argsort(far, kind="stable")[:s.shortlist]
    return idx, far[idx]


def by_references(library, refs, z: np.ndarray, s: Settings = DEFAULTS) -> Retrieval:
    """The ``s.shortlist`` fonts nearest in code (of the monospace ones for references of a
    monospace design), ranked by their references (module text); by code alone where the
    nearest-font asset does not hold the reference characters."""
    chars = [c for c in refs.chars if library.holds(c)]
    if not chars:
        return by_code(library, z, s.shortlist)
    images = reference_images(refs, s.retrieval_size)[[refs.chars.index(c) for c in chars]]
    if s.retrieval_among == "library":
        idx, d = library_distances(library, chars[:s.search_chars], images[:s.search_chars], refs.monospaced, s)
    else:
        idx = shortlist_of(library, z, s.shortlist, refs.monospaced, s.min_monospaced)
        d = reference_distances(library, idx, chars, images)
    order = np.argsort(d, kind="stable")
    return Retrieval(np.asarray(idx, int)[order], d[order].astype(np.float64), "references")


def retrieve(library, z: np.ndarray, refs=None, s: Settings = DEFAULTS) -> Retrieval | None:
    """The ranking a generation uses: by references where there are any and the assets allow,
    else by code; None without a style map."""
    if library.style_map is None:
        return None
    if refs is not None and refs.outlines and library.outlines is not None:
        return by_references(library, refs, z, s)
    return by_code(library, z, s.shortlist)


def lenders(library, ranking: Retrieval | None, z: np.ndarray, policy: str, s: Settings = DEFAULTS) -> Retrieval | None:
    """The fonts of ``ranking`` (by code where there is none) whose licence lets them lend
    glyphs under ``policy`` (``model.data.licences``), in the ranking's order: the nearest-font
    and as-is candidates, the target's retrieved glyphs and the letter check's fall-back come
    from these only."""
    if library.style_map is None:
        return None
    ranking = ranking if ranking is not None else by_code(library, z, s.shortlist)
    if policy == "any":
        return ranking
    keep = np.array([library.may_lend(i, policy) for i in ranking.order], bool)
    return Retrieval(ranking.order[keep], ranking.distance[keep], ranking.by)


def borrowing(library, ranking: Retrieval | None, refs, z: np.ndarray, s: Settings = DEFAULTS) -> Retrieval | None:
    """With ``Settings.nearest_among`` "library" or "both" and a ranking by the references over the
    shortlist, the whole library ranked by the references (``by_references`` over every font),
    of the fonts that may lend under ``Settings.licences``: where the nearest-font candidates
    come from (instead of or beside the lenders: ``Brief.borrowed``). None otherwise."""
    if s.nearest_among not in ("library", "both") or ranking is None or ranking.by != "references" or \
            s.retrieval_among == "library":
        return None
    whole = by_references(library, refs, z, replace(s, retrieval_among="library"))
    return lenders(library, whole, z, s.licences, s)


def nearest(library, z: np.ndarray, k: int, ranking: Retrieval | None = None) -> tuple[np.ndarray, np.ndarray]:
    """The ``k`` closest fonts of ``ranking`` where there is one, else the ``k`` nearest in code."""
    return ranking.nearest(k) if ranking is not None else library.nearest(z, k)
