"""The fonts the page can name, and what each name stands for: the style map's training
fonts (under names made unique), the session's generated fonts ("★ <name>", among them
those made from the fonts it uploaded) and the example fonts offered for few-shot
generation. Nothing else: a name is looked up in these lists and never opened as a path
(``Studio.latent_of`` would open any file a client names)."""
from __future__ import annotations

import base64
import glob
import json
import math
import os

import numpy as np

from model import EXAMPLES_DIR, ROOT
from model.report import preview as P
from model.synthesis.settings import DEFAULTS

from . import session
from .checks import MAX_NAME, Refused, limited, quoted

FONT_TYPES = [".ttf", ".otf", ".ttc", ".otc", ".pfb", ".pfa", ".t1"]  # what the font upload takes
GENERATED = "★ "  # prefix that tells a session's generated fonts from the map's in the A/B lists
OFFERED = 50  # the most of the map's names a font list holds at once; typing asks the server for others
HOVER_WORD = "Hamburg"  # set in a training font's own outlines on the map's hover card


def example_fonts() -> dict:
    """Example fonts, name → path: the ones shipped in assets/examples (test-split fonts
    under free licences), then, if the dataset is on this machine, its test split."""
    out = {}
    for p in sorted(glob.glob(os.path.join(EXAMPLES_DIR, "*"))):
        if p.lower().endswith(tuple(FONT_TYPES)):
            out[os.path.splitext(os.path.basename(p))[0].replace("-", " ")] = p
    for index in sorted(glob.glob(os.path.join(ROOT, "data", "*", "index.json"))):
        try:
            with open(index) as f:
                fonts = json.load(f).get("fonts", [])
        except (OSError, ValueError):
            continue
        for rec in fonts:
            if rec.get("split") == "test" and os.path.exists(rec.get("path", "")) and rec.get("face", 0) == 0:
                name = rec.get("full_name") or os.path.basename(rec["path"])
                if len(name) > 2 and name not in out:
                    out[f"{name} (test split)"] = rec["path"]
    return out


class Fonts:
    """Names → latent codes for one loaded ``Studio`` (shared by all sessions, read-only)."""

    def __init__(self, studio):
        self.studio = studio
        self.map = studio.style_map
        self.examples = example_fonts()
        self.categories = studio.library.categories
        # the map's names, made unique (a family may ship the same full name twice)
        self.names, self.index = [], {}
        for i, n in enumerate(self.map.names() if self.map is not None else []):
            shown = n if n not in self.index else f"{n} ({i})"
            self.names.append(shown)
            self.index[shown] = i

    def word(self, i: int) -> str:
        """``HOVER_WORD`` set in training font ``i``'s own outlines, at their own advances, as an
        SVG data URI ("" where the outline asset is missing or lacks its letters)."""
        lib, chars = self.studio.library, self.studio.chars
        letters = "".join(dict.fromkeys(HOVER_WORD))
        if lib.outlines is None or not 0 <= i < len(self.map) or any(c not in chars for c in letters):
            return ""
        outlines = dict(zip(letters, lib.glyphs(i, letters)))
        if not all(outlines.values()):
            return ""
        own = {c: float(self.map.advance[i][chars.index(c)]) for c in letters}
        advances = {c: a if math.isfinite(a) else 0.6 for c, a in own.items()}
        svg = P.typeset(outlines, advances, HOVER_WORD, em=44).svg
        return "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode()

    def choices(self, state, query: str = "") -> list:
        """What a font list (A, B, the selected font) offers for the text typed into it: the
        session's fonts whose name holds ``query`` (any case), newest first, then the map's
        (``find``). A few dozen names: the page never carries the map's thousands."""
        q = query.strip().lower()
        own = [GENERATED + n for n in session.generated_names(state) if q in n.lower()] if state else []
        return own + self.find(query)

    def find(self, query: str, limit: int = OFFERED) -> list:
        """The map's names that contain ``query`` (any case), at most ``limit``: the exact name
        first, then those that begin with it, then the others, each group in the map's order;
        nothing typed: the map's first ``limit``."""
        q = limited(query, MAX_NAME, "the search").strip().lower()
        if not q:
            return self.names[:limit]
        exact, starts, rest = [], [], []
        for n in self.names:
            low = n.lower()
            if q in low:
                (exact if low == q else starts if low.startswith(q) else rest).append(n)
        return (exact + starts + rest)[:limit]

    def latent(self, name: str, state) -> np.ndarray:
        """The code of a font the page names: one of the map's, or one this session made
        (with or without its "★ "). Any other text is refused without touching the disk."""
        name = limited(name, MAX_NAME, "a font name")
        if not name.strip():
            raise Refused("choose a font (click the map or use the list)")
        if name in self.index:
            return self.map.latents[self.index[name]]
        own = name[len(GENERATED):] if name.startswith(GENERATED) else name
        z = session.generated_latent(state, own) if state else None
        if z is None:
            raise Refused(f"no font named {quoted(own)} on the style map or in this session")
        return z

    def place(self, z) -> list:
        """Where ``z`` falls on the map, [x, y] (the origin without a map)."""
        if self.map is None:
            return [0.0, 0.0]
        return [round(float(v), 3) for v in self.map.place(z)]

    def point(self, index: int, state) -> str | None:
        """The name of a map point: a training font (index ≥ 0) or the session's font −1 − index."""
        if index >= 0:
            return self.names[index] if index < len(self.names) else None
        name = session.generated_at(state, -1 - index)
        return GENERATED + name if name is not None else None

    def search(self, query: str) -> tuple[list, int | None]:
        """The map's fonts whose name contains ``query`` (any case), and the best of them: the
        exact name, else the shortest."""
        q = query.strip().lower()
        hits = [i for i, n in enumerate(self.names) if q in n.lower()]
        if not hits:
            return hits, None
        exact = [i for i in hits if self.names[i].lower() == q]
        return hits, exact[0] if exact else min(hits, key=lambda i: len(self.names[i]))

    def ends(self) -> tuple[str | None, str | None]:
        """The interpolation's first A and B: two readable text faces far apart on the map that
        may lend under the default licence policy (``Library.text_pair``: their interpolation is
        their outlines blended); where the map has no two such fonts, its first font and the one
        farthest from it."""
        a = self.names[0] if self.names else None
        if self.map is None or len(self.map) <= 1:
            return a, None
        pair = self.studio.library.text_pair(DEFAULTS.licences)
        if None not in pair:
            return self.names[pair[0]], self.names[pair[1]]
        lat = self.map.latents
        return a, self.names[int(np.argmax(np.linalg.norm(lat - lat[0], axis=1)))]
