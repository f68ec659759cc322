"""The candidate pool: per glyph the outlines a font's glyph may be made from, each with its
history, and how the summary writes them down.

A pool is {char: [Candidate]} over the characters the checkpoint draws, in the order of its
synthesized images. A ``Candidate`` is an identity — its source (``model.synthesis.sources``:
model, nearest, trace; reference for the user's own glyph), a detail ("sample 3", a font's
name, "vtracer"), the outline it entered with, whether it is frozen (judged as it is, never
refined) — plus its attempts: one ``Attempt`` per stage it went through (raw: as pooled; coarse:
refined at 64²; fine: refined at 128², judged at 256², overlaps removed), each with its
outline and the judge's verdict on it (``model.synthesis.judge``). Nothing is overwritten: the
stage, outline and scores a reader asks for are those of the latest attempt, the 64² score
that of its coarse attempt, and ``intact`` the latest outline the letter check passed.

``candidate_row`` and ``score_entry`` are the summary's rows of a candidate and of a glyph's
chosen one.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from model.outline.glyph import command_count

NAN = float("nan")


@dataclass
class Attempt:
    """One stage of a candidate: its outline there and the verdict on it."""

    stage: str  # raw | coarse | fine
    outline: list
    l1: float = NAN  # L1 to the image: at 64² (coarse), at 256² (fine); none raw
    score: float = NAN  # the selection score of this stage (raw: L1 at 64² + compactness)
    raw_l1: float = NAN  # fine: the unrefined outline's L1 at 256²
    ink: float = 0.0  # fine: coverage sum at 64²
    moved: float = NAN  # fine: L1 at 256² between this outline and the one the candidate entered with
    broken: bool = False  # fails the letter check (``model.synthesis.letter_check``)
    checked: bool = False  # the letter check has seen this attempt


@dataclass
class Candidate:
    """One candidate outline of a glyph and its attempts."""

    source: str  # model | nearest | trace | reference
    detail: str
    raw: list  # the outline as it entered the pool
    frozen: bool = False  # judged as it is, never refined (a retrieved font's own glyph)
    attempts: list = field(default_factory=list)
    variant: str = ""  # how a borrowed glyph was changed before it entered ("weight-matched")

    def attempt(self, stage: str, outline, **verdict) -> Attempt:
        """A new attempt at ``stage`` (the letter check's last word carries over until it speaks)."""
        a = Attempt(stage, outline, **verdict)
        if "broken" not in verdict and self.attempts:
            a.broken = self.attempts[-1].broken
        self.attempts.append(a)
        return a

    def _latest(self, stage: str) -> Attempt | None:
        return next((a for a in reversed(self.attempts) if a.stage == stage), None)

    @property
    def last(self) -> Attempt | None:
        return self.attempts[-1] if self.attempts else None

    @property
    def stage(self) -> str:
        return self.attempts[-1].stage if self.attempts else "raw"

    @property
    def outline(self):
        return self.attempts[-1].outline if self.attempts else self.raw

    @property
    def raw_score(self) -> float:
        a = self._latest("raw")
        return a.score if a else NAN

    @property
    def score(self) -> float:
        """The selection score at its stage (none before refinement)."""
        return self.attempts[-1].score if self.attempts and self.stage != "raw" else NAN

    @property
    def coarse_score(self) -> float:
        """The score after the 64² stage (a candidate that entered later: its first score)."""
        a = self._latest("coarse") or next((a for a in self.attempts if a.stage != "raw"), None)
        return a.score if a else NAN

    @property
    def l1(self) -> float:
        return self.attempts[-1].l1 if self.attempts else NAN

    @property
    def raw_l1(self) -> float:
        a = self._latest("fine")
        return a.raw_l1 if a else NAN

    @property
    def ink(self) -> float:
        a = self._latest("fine")
        return a.ink if a else 0.0

    @property
    def broken(self) -> bool:
        return bool(self.attempts and self.attempts[-1].broken)

    @property
    def intact(self) -> tuple | None:
        """(stage, outline) of the latest attempt the letter check passed."""
        a = next((a for a in reversed(self.attempts) if a.checked and not a.broken), None)
        return (a.stage, a.outline) if a else None

    @property
    def commands(self) -> int:
        return command_count(self.outline)

    def label(self) -> str:
        return {"model": f"model {self.detail}",
                "nearest": f"nearest font {self.detail}" + (", as it is" if self.frozen else "") +
                           (f", {self.variant}" if self.variant else ""),
                "trace": f"traced image ({self.detail})",
                "reference": f"your reference ({self.detail})",
                "blend": f"interpolated outline ({self.detail})"}.get(self.source, self.source)


# ---------------------------------------------------------------------- summaries


def _r(v):
    return None if v != v else round(float(v), 5)


def candidate_row(x: Candidate, stage: bool = False) -> dict:
    """A candidate as the summary records it (with its stage where ``stage``)."""
    row = {"source": x.source, "detail": x.detail}
    if x.frozen:
        row["as_is"] = True  # a retrieved font's own glyph, never refined
    if x.variant:
        row["variant"] = x.variant
    if stage:
        row["stage"] = x.stage
    row.update({"raw_l1": _r(x.raw_l1), "refined_l1": _r(x.l1) if x.stage == "fine" else None,
                "commands": x.commands})
    return row


def score_entry(pool: dict, choice: dict, budgets: dict, c: str) -> dict:
    """The summary's ``scores`` entry of one glyph: its chosen candidate and budget."""
    i = choice.get(c)
    if i is None:
        return {"source": None, "commands": 0}
    entry = {**candidate_row(pool[c][i]), "budget": budgets.get(c)}
    if pool[c][i].broken:
        entry["letter_check"] = "failed by every candidate"
    return entry
