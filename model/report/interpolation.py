"""Is an interpolation really in between? (issue 28, item 4, its targets.)

    python -m model.cli.interpolation --pair "DejaVu Sans" "DejaVu Serif" --licences any \
        [--pair A B ...] [--steps 11] [--no-refine] [--json FILE]

For each pair of fonts (style-map names or font files), the whole pipeline makes the font at
``--steps`` values of λ from 0 to 1 (``Studio.make_font``, refinement on unless ``--no-refine``);
its 48 non-reference letters are rendered at 64² (``model.report.identity``) and compared with
the two fonts' own letters:

- ``to_a``/``to_b``: mean L1 of each step's letters to A's and B's — the distance to A must grow
  with λ and the distance to B shrink (``monotonic``), and at λ = 0 and 1 be ≈ 0;
- ``step``: the change between neighbouring steps; ``jump`` = the largest over the mean (≤ 2:
  no jumps);
- at λ = 0.5 the whole training library is searched (``identity.LibraryImages``): ``third``,
  the library fonts other than A and B closer to the output than both of them are, and the
  nearest of them — a font within ``identity.TWIN`` of A's or B's own letters (another build of the same
  design) counts as that font, not a third (``twins_of_ends``);
- where each step's glyphs came from (interpolated outlines, the two fonts' own, model, trace).
"""
from __future__ import annotations

import json
import time

import numpy as np

from model.report import identity as I
from model.synthesis import fontmeta


def _own_letters(end, chars: str) -> np.ndarray:
    return I.letter_images({c: end.outlines.get(c) or [] for c in chars}, chars)


def measure_pair(studio, a: str, b: str, steps: int, s, refine: bool, library_images=None) -> dict:
    """One pair's figures (the module text)."""
    chars = I.LETTERS
    ts = np.linspace(0.0, 1.0, steps)
    images, sources, seconds, ends = [], [], [], None
    for t in ts:
        d = studio.design("interpolate", a=a, b=b, t=float(t))
        t0 = time.perf_counter()
        res = studio.make_font(d, s, refine=refine)
        seconds.append(time.perf_counter() - t0)
        ends = d.ends or ends
        images.append(I.letter_images({c: res.final.get(c) or [] for c in chars}, chars))
        kinds = {}
        for kind, _ in fontmeta._glyph_sources(res).values():
            kinds[kind] = kinds.get(kind, 0) + 1
        sources.append(kinds)
    own_a, own_b = _own_letters(ends.a, chars), _own_letters(ends.b, chars)
    to_a = [I.mean_l1(x, own_a) for x in images]
    to_b = [I.mean_l1(x, own_b) for x in images]
    step = [I.mean_l1(images[k + 1], images[k]) for k in range(steps - 1)]
    out = {"a": ends.a.name, "b": ends.b.name, "t": [round(float(t), 3) for t in ts],
           "apart": I.mean_l1(own_a, own_b), "to_a": to_a, "to_b": to_b, "step": step,
           "jump": float(max(step) / np.mean(step)) if np.mean(step) > 0 else 0.0,
           "monotonic": bool((np.diff(to_a) > 0).all() and (np.diff(to_b) < 0).all()),
           "sources": sources, "seconds_per_font": float(np.mean(seconds))}
    if library_images is not None:
        mid = images[steps // 2]
        d = library_images.distances(mid)
        da, db = I.mean_l1(mid, own_a), I.mean_l1(mid, own_b)
        names = library_images.names
        # a font drawn as A or B (a twin: another build or a renamed copy) is A or B, not a third
        twin = (library_images.distances(own_a) < I.TWIN) | (library_images.distances(own_b) < I.TWIN)
        others = [k for k in range(len(names)) if names[k] not in (ends.a.name, ends.b.name) and not twin[k]]
        closer = [k for k in others if d[k] < min(da, db)]
        k = min(others, key=lambda k: d[k])
        out.update({"mid_to_a": da, "mid_to_b": db, "third_closer": len(closer),
                    "nearest_third": names[k], "nearest_third_distance": float(d[k]),
                    "twins_of_ends": sorted(names[j] for j in np.nonzero(twin)[0]
                                            if names[j] not in (ends.a.name, ends.b.name))})
    return out


def markdown(rows: list) -> list:
    out = ["| A | B | A–B | to A at 0 / 1 | to B at 0 / 1 | monotonic | jump (max/mean step) | "
           "third fonts closer at ½ (nearest, its L1; A's, B's) | glyphs at ½ | s/font |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        mid = r["sources"][len(r["sources"]) // 2]
        third = (f"{r['third_closer']} ({r['nearest_third']}, {r['nearest_third_distance']:.4f}; "
                 f"{r['mid_to_a']:.4f}, {r['mid_to_b']:.4f})" if "third_closer" in r else "—")
        out.append(f"| {r['a']} | {r['b']} | {r['apart']:.4f} | {r['to_a'][0]:.4f} / {r['to_a'][-1]:.4f} | "
                   f"{r['to_b'][0]:.4f} / {r['to_b'][-1]:.4f} | {'yes' if r['monotonic'] else 'no'} | "
                   f"{r['jump']:.2f} | {third} | {', '.join(f'{k} {v}' for k, v in sorted(mid.items()))} | "
                   f"{r['seconds_per_font']:.1f} |")
    return out


def report(studio, pairs: list, steps: int, s, refine: bool, search: bool = True, log=None) -> list:
    """``measure_pair`` of every pair (the library rendered or loaded once) → rows; each row's
    figures are written to ``log`` as a line of JSON as it is done."""
    lib = I.LibraryImages.cached(studio.library) if search else None
    rows = []
    for a, b in pairs:
        rows.append(measure_pair(studio, a, b, steps, s, refine, lib))
        if log is not None:
            print(json.dumps({k: v for k, v in rows[-1].items() if k != "sources"}), file=log, flush=True)
    return rows
