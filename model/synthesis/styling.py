"""The named style sliders applied to a font's code: each stops where it would stop doing what
it names.

``model.data.style_directions`` moves a code along each slider's direction and stops it at
the library's own range of the trait (the ``EDGE`` percentiles of the fonts). The decoder
gives out before that on many fonts: a light face made lighter loses its hairlines, a small
x-height made smaller closes its counters (an ExtraLight Barlow at weight −2.5 came back
back-slanted, a Darker Grotesque's capitals lost their tops), and a bolder code is also drawn
wider. So each slider's reach from a font, either way, is walked on the letters it draws: the
probe letters (``model.outline.traits.ALL_LETTERS``) are synthesized at 256² every
``Settings.style_probe_step`` spreads out to the slider's end (the library's edge or
``Limits.style_reach``), and the reach ends at the last step before one where more than
``Settings.style_break_letters`` letters fall apart or fill in — more ink parts or fewer
holes than the font's own (``letter_check.topology``: "breaks"; a Black face's closed
counters opening as it lightens is no break), the named trait measured on them rises by less
than ``Settings.style_min_gain`` spreads over the step ("stalls": where it flattens, the
measure's jitter between the steps would make the slider go back and forth), or another controlled trait has moved from the font's own by more than
``Settings.style_drift`` spreads and more than ``Settings.style_share`` of the named trait's
own move ("couples:TRAIT": a slider that moved another trait more than its own would not be doing
what it names; below that the measures of contrast and serifs on drawn letters jitter by
0.3–0.5 spreads from one code to the next, and a bolder cut's contrast falls as a bold
face's does). Found once per font, slider and side, the reach makes
a slider hold still past it (the same move for every amount beyond), and the slider says
where it stopped and why (``Styled.held``; "edge": the library's range). Several sliders at
once each keep their own reach.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from model.data.style_directions import drawn
from model.outline.traits import ALL_LETTERS
from model.synthesis.letter_check import topology
from model.synthesis.settings import DEFAULTS, LIMITS, Settings

PROBE = ALL_LETTERS  # the letters a move is tried on


@dataclass
class Styled:
    z: np.ndarray  # the moved code
    moved: dict  # slider → how far it moved its trait (spreads of the library)
    held: dict = field(default_factory=dict)  # slider → why it stopped short: "edge" or "breaks"


class Styler:
    """Applies the sliders of ``directions`` (a ``StyleDirections``) with ``draw(z)`` → the
    probe letters' 256² images at code ``z``. Each slider's reach either way from a font is
    found once (``reach``) and kept for the last ``kept`` fonts, so a slider's move is the same
    for the same amount and holds still past its stop."""

    def __init__(self, directions, draw, s: Settings = DEFAULTS, reach: float = LIMITS.style_reach, kept: int = 16):
        self.directions, self.draw, self.s, self.most, self.kept = directions, draw, s, reach, kept
        self._found = {}  # the starting code's bytes → {"start": what its letters are, (slider, ±1): reach}

    def _look(self, z: np.ndarray) -> tuple:
        """(the probe letters' parts and holes, their controlled traits in spreads) at ``z``."""
        images = self.draw(z)
        return [topology(img, self.s.speck) for img in images], drawn(self.directions, images)

    def _of(self, z0: np.ndarray) -> dict:
        key = z0.tobytes()
        if key not in self._found:
            if len(self._found) >= self.kept:
                self._found.pop(next(iter(self._found)))
            self._found[key] = {"start": self._look(z0)}
        return self._found[key]

    def _fails(self, start: tuple, here: tuple, last: float, k: int, sign: int) -> str | None:
        """Why the letters ``here`` are past the slider's stop (the module text), or None."""
        if sum(p1 > p0 or h1 < h0 for (p0, h0), (p1, h1) in zip(start[0], here[0])) > self.s.style_break_letters:
            return "breaks"
        own, others = here[1][k], np.delete(here[1] - start[1], k)
        if not np.isfinite(own) or sign * (own - last) < self.s.style_min_gain:
            return "stalls"
        drift = np.where(np.isfinite(others), np.abs(others), 0.0)
        if drift.max(initial=0.0) > max(self.s.style_drift, self.s.style_share * abs(own - start[1][k])):
            return "couples:" + [t for i, t in enumerate(self.directions.traits) if i != k][int(drift.argmax())]
        return None

    def reach(self, z0: np.ndarray, name: str, sign: int) -> tuple:
        """(how far the slider ``name`` may move from ``z0`` upward (``sign`` +1) or downward
        (−1), in spreads; why it stops there — "edge", "breaks", "stalls" or "couples:TRAIT" —
        or None where the whole reach is free)."""
        z0 = np.asarray(z0, np.float32)
        found = self._of(z0)
        if (name, sign) not in found:
            d, k = self.directions, self.directions.traits.index(self.directions.slider_trait(name))
            edge = abs(float(d.steps(z0, {name: sign * self.most})[k]))
            room, why = 0.0, ("edge" if edge < self.most - 1e-6 else None)
            last = found["start"][1][k]
            for a in np.append(np.arange(self.s.style_probe_step, edge, self.s.style_probe_step), edge):
                here = self._look(d.shifted(z0, d.steps(z0, {name: sign * float(a)})))
                failed = self._fails(found["start"], here, last, k, sign) if a > 0 else None
                if failed:
                    why = failed
                    break
                room, last = float(a), here[1][k]
            found[(name, sign)] = (room, why)
        return found[(name, sign)]

    def styled(self, z0: np.ndarray, amounts: dict) -> Styled:
        """``z0`` with each slider of ``amounts`` moved ({name: spreads}; the module text), each
        as far as its ``reach`` allows."""
        d = self.directions
        z0 = np.asarray(z0, np.float32)
        d.steps(z0, amounts)  # refuses names that are no slider and amounts that are no number
        moved, held = {}, {}
        for name, v in (amounts or {}).items():
            v = float(v)
            room, why = self.reach(z0, name, 1 if v > 0 else -1) if v else (0.0, None)
            moved[name] = float(np.sign(v) * min(abs(v), room))
            if abs(v) > room + 1e-6:
                held[name] = why or "edge"
        return Styled(d.shifted(z0, d.steps(z0, moved)), moved, held)
