"""The brief: everything known about one font before its glyphs are chosen, made once.

``prepare`` turns what the studio's networks said of a code (its synthesized images, the
references' code μ and how well the decoder redraws them) and the library into a ``Brief``:

- ``z``, ``refs``, ``chars`` (the checkpoint's characters, the images' order), ``settings``;
- ``synthesized``: DeepVecFont's own 64² and 256² images of the code;
- ``ranking``: the training fonts closest to the design (``model.synthesis.retrieval``: by the
  references where there are any, else by code), asked by every "nearest fonts" question;
  ``lenders``: those of them whose licence lets them lend glyphs under ``Settings.licences``
  (``retrieval.lenders``), the only fonts whose glyphs enter the target, the pool or the
  letter check's fall-back; ``twins``: the lenders whose own letters draw the references (within
  ``Settings.twin``): their glyphs are the design, and the identity charge spares them;
  ``borrowing``: with ``Settings.nearest_among`` "library" or "both", the whole library ranked
  by the references (licences as the lenders'), whose first fonts lend the nearest-font
  candidates instead of or beside the lenders' (``borrowed``), the target and the checks
  keeping the shortlist's;
- ``target``: the images candidates are judged against (``model.synthesis.target``): with
  references the retrieval-conditioned synthesis net's where the studio has one, else the
  blend of the synthesized images with the retrieved fonts' glyphs; without, the synthesized
  images. The synthesized images' distance in the blend is the references' L1 at the code they
  were drawn from (the fitted one);
- ``budgets``: commands per glyph (``model.synthesis.budgets``);
- ``ends``: an interpolation's two fonts (``model.synthesis.ends``), whose outlines, where they
  are compatible, are the glyphs between them (``blending``);
- ``check``: the expectation of each letter — its structures, the stroke that tells it from its
  partner, how much it turns (``model.synthesis.letter_check``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from model.synthesis import retrieval, target
from model.synthesis.budgets import budgets
from model.synthesis.letter_check import LetterCheck
from model.synthesis.references import References
from model.synthesis.settings import DEFAULTS, Settings


@dataclass
class Brief:
    z: np.ndarray
    refs: References | None
    chars: str
    synthesized: tuple  # (64² (n, 64, 64), 256² (n, 256, 256))
    target: target.Target
    ranking: retrieval.Retrieval | None
    lenders: retrieval.Retrieval | None
    budgets: dict
    check: LetterCheck
    settings: Settings = DEFAULTS
    lending: frozenset = frozenset()  # the names of the lenders' fonts
    twins: frozenset = frozenset()  # the lenders whose own letters draw the references (``Settings.twin``)
    notes: list = field(default_factory=list)
    ends: object = None  # an interpolation's two fonts (``model.synthesis.ends.Ends``), or None
    borrowing: retrieval.Retrieval | None = None  # where the nearest-font candidates come from, if not the lenders

    def borrowed(self, k: int) -> np.ndarray:
        """The style-map indices of the fonts the nearest-font and as-is candidates come from:
        the lenders' first ``k``; with ``Settings.nearest_among`` "library" the whole library's
        (``borrowing``) instead, with "both" those beside them."""
        mine = self.lenders.nearest(k)[0]
        if self.borrowing is None:
            return mine
        theirs = self.borrowing.nearest(k)[0]
        if self.settings.nearest_among == "library":
            return theirs
        have = set(mine.tolist())
        return np.concatenate([mine, [i for i in theirs if i not in have]]).astype(int)

    def lends(self, i: int, char: str, k: int) -> bool:
        """Whether the borrowed font ``i`` lends ``char``: the lenders' first ``k`` every glyph, the
        library's look-alike beside them the letters only unless ``Settings.borrow_beyond``."""
        return self.settings.borrow_beyond or char.isalpha() or int(i) in self.lenders.nearest(k)[0]

    @property
    def between(self) -> bool:
        """Whether this is an interpolation whose glyphs come from its two fonts or the model
        alone, never a third font (``Settings.morph`` and the two fonts' outlines known)."""
        return self.ends is not None and self.settings.morph

    @property
    def blending(self) -> bool:
        """Whether the interpolation's glyphs come from its two fonts' outlines (``between``, and
        the licence policy lets both fonts lend)."""
        return self.between and self.ends.lends(self.settings.licences)

    @property
    def images64(self) -> np.ndarray:
        return self.target.images64

    @property
    def images256(self) -> np.ndarray:
        return self.target.images256

    def slot(self, char: str) -> int:
        """The index of a character's images."""
        return self.chars.index(char)


def prepare(library, z: np.ndarray, refs, chars: str, synthesized: tuple, mu=None, far: float | None = None,
            analogy=None, s: Settings = DEFAULTS, ends=None) -> Brief:
    """The brief of the module text. ``mu``: the references' code (the encoder's μ), which ranks
    the training fonts; ``far``: the decoder's references' L1 at ``z``; ``analogy``: the
    retrieval-conditioned synthesis net, or None; ``ends``: an interpolation's two fonts."""
    img64, img256 = synthesized
    ranking = retrieval.retrieve(library, mu if refs else z, refs, s)
    lenders = retrieval.lenders(library, ranking, z, s.licences, s)
    borrowing = retrieval.borrowing(library, ranking, refs, mu if refs else z, s)
    twins = frozenset(library.name(i) for i, d in zip(lenders.order, lenders.distance) if d < s.twin) \
        if lenders is not None and lenders.by == "references" else frozenset()
    if refs and s.blend:
        if analogy is not None:
            tgt = target.synthesize(analogy, library, lenders, refs, chars, img64, img256, far,
                                    retrieval.reference_images(refs), s)
        else:
            tgt = target.blend(library, lenders, chars, img64, img256, far, s)
        if not twins:  # a twin's glyphs are the design itself: the blend holds them
            tgt = target.with_own(tgt, img64, img256, s.own_share)
    else:
        tgt = target.Target(img64, img256)
    plan = budgets(library, z, refs, chars, ranking, s)
    check = LetterCheck.build(library, z, chars, tgt.images256, ranking, refs, s) if s.check_letters \
        else LetterCheck(settings=s)
    lending = frozenset(library.name(i) for i in lenders.order) if lenders is not None else frozenset()
    return Brief(np.asarray(z), refs, chars, synthesized, tgt, ranking, lenders, plan, check, s, lending, twins,
                 ends=ends, borrowing=borrowing)
