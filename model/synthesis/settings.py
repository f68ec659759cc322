"""Every knob and tuned number of a generation, in one frozen record.

``Settings`` is what one generated font is made with; ``DEFAULTS`` the shipped choice. The
command line and the app build one (``dataclasses.replace(DEFAULTS, samples=…)``), the
limits check it (``model.synthesis.limits.check_settings``) and the evaluation sweeps it
(``python -m model.evaluate --set turn_weight=0.3``). Each field says in one line what it
does; the measurements that chose its value are in ``docs/measurements.md`` under the
heading named in brackets (its opening words), the numbers the code's comments used to carry
under "Where the settings' numbers come from", and their history is in git, not here.

``LIMITS`` are the ranges a person may ask for (the command line's and the app's bounds).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from types import MappingProxyType

# The corpus' mean command count of each digit and mark (data/corpus75, training split, 4,403
# fonts, over the fonts that have the glyph): the budgets of characters an outline asset lacks
_TYPICAL_COMMANDS = {"0": 19.7, "1": 12.7, "2": 22.1, "3": 28.5, "4": 19.9, "5": 24.2, "6": 26.2, "7": 11.8,
                     "8": 31.1, "9": 26.1, ".": 7.0, ",": 9.5, ":": 14.0, ";": 16.4, "!": 14.1, "?": 26.7,
                     "'": 6.6, '"': 13.3, "-": 5.8, "(": 11.8, ")": 11.8, "&": 37.0, "/": 6.4}
_PAIRS = {"Q": "O", "G": "C", "R": "P", "E": "F", "h": "n", "j": "i", "y": "v"}


def _frozen(d: dict):
    return field(default_factory=lambda: MappingProxyType(dict(d)))


@dataclass(frozen=True)
class Settings:
    # --- the candidate pool ------------------------------------------------------------
    sources: tuple = ("model", "nearest", "trace")  # candidate sources, in pool order [Generation]
    samples: int = 20  # model samples per glyph, the paper's N_s [Generation]
    seq_temperature: float = 0.6  # the decoder's sampling temperature for candidates [Generation]
    seed: int = 0  # seeds the samples (and a random font's code)
    keep: int = 3  # model samples per glyph kept in the pool after the raw scores [Generation]
    image_batch: int = 32  # glyphs the image decoder and super-resolution draw at once (the same images as all at once) [A 158-glyph font in 15 s]
    k_nearest: int = 1  # training fonts whose glyphs are candidates [Generation]
    neighbours: int = 5  # the training fonts nearest the design: budgets, spacing, metrics, checks, SVG placement
    check_letters: bool = True  # candidates that break their letter's structure rank last [The letter check of the selection]
    blend: bool = True  # with references, judge against the synthesized images blended with retrieved fonts
    own_share: float = 0.65  # the synthesized images' own share of that target beside the blend (1: them alone) [A target that keeps the design: the synthesized images' own share]
    ink_match: float = 0.6  # how far each refined letter lighter than its predicted ink moves toward it (log ratio; 0: off), at a stroke width of ink_stroke [Each letter's weight from the fonts that lent it]
    ink_stroke: float = 0.0625  # the stroke width (canvas units, 2 × area / perimeter) at which a lighter letter moves ink_match of the way: one of width w moves ink_match × (ink_stroke / w) ** ink_stroke_power [Each letter's weight from the fonts that lent it]
    ink_stroke_power: float = 0.5  # … (0: every lighter letter moves ink_match of the way) [Each letter's weight from the fonts that lent it]
    ink_match_least: float = 0.4  # … but at least this share and at most all of it [Each letter's weight from the fonts that lent it]
    ink_thin: float = 1.0  # … and for a letter heavier than its prediction (thinning a misplaced stroke costs no L1) [Each letter's weight from the fonts that lent it]
    ink_fitted: float = 0.4  # the share (log) of each letter's predicted ink from the letter-ink model fitted on the library, the lenders' median the rest (0: lenders alone) [Each letter's weight from the fonts that lent it]
    ink_match_beyond: float = 0.5  # the same for the glyphs beyond the letters (digits, punctuation, symbols) [Each letter's weight from the fonts that lent it]
    ink_lenders: int = 5  # the nearest fonts whose letter-to-reference ink ratios predict each letter's ink [Each letter's weight from the fonts that lent it]
    ink_lender_search: int = 2  # … found among this many times as many nearest fonts (those with every glyph) [Each letter's weight from the fonts that lent it]
    ink_min_log: float = 0.01  # a smaller move (log ink ratio) is left undone [Each letter's weight from the fonts that lent it]
    ink_lenders_from: str = "library"  # where those fonts are looked for: "library" (all fonts, by how their references look) or "ranking" (the retrieval's shortlist) [Each letter's weight from the fonts that lent it]
    ink_leave: float = 1e9  # at most this much of a letter's gap to its prediction (log ink) is left undone [Each letter's weight from the fonts that lent it]
    ink_fold: float = 1.0  # a move may add at most this share of the glyph's ink as folded contour (a loop the offset turned over; 1: unchecked) [Each letter's weight from the fonts that lent it]
    ink_shares: tuple = (1.0, 0.5)  # the shares of each move tried in turn, the first that keeps its parts and holes taken [Each letter's weight from the fonts that lent it]
    ink_rounds: int = 3  # Newton's steps of the offset that gives a glyph its ink [Each letter's weight from the fonts that lent it]
    keep_references: bool = True  # the user's reference glyphs come back as given
    licences: str = "ofl"  # whose glyphs may be borrowed: "ofl" (fonts the result may ship under the OFL) or "any"
    # --- interpolation between two fonts' outlines ---------------------------------------
    morph: bool = True  # an interpolation's glyphs are its two fonts' outlines interpolated where compatible [Interpolation between outlines]
    morph_max_shift: float = 0.25  # paired contours' centres at most this far apart (canvas units)
    morph_pair_tol: float = 0.02  # points of the two contours this close in length fraction are one point
    morph_min_area: float = 0.3  # half way, a contour keeps this share of its smaller end's area (no twist)
    # --- scores ------------------------------------------------------------------------
    compactness: float = 0.005  # score per share of commands over the letter's budget [Generation]
    default_budget: float = 25.0  # commands per letter when neither references nor the outline asset say
    typical_commands: MappingProxyType = _frozen(_TYPICAL_COMMANDS)  # budgets the outline asset cannot measure
    typical_letter: float = 20.7  # the corpus' mean commands of a letter
    min_budget: int = 5  # no glyph's budget is below this
    turn_weight: float = 0.3  # score per unit of |log| turning off the expected [Outlines that turn like the design]
    weight_transfer: bool = False  # with references, each nearest font also lends its glyphs offset to the references' weight [Trait transfer]
    min_weight_offset: float = 0.002  # canvas units: a smaller offset is no change of weight
    identity_weight: float = 2.0  # score per unit of a borrowed glyph's closeness to its own font beyond the image's [A selection that prefers identity]
    # --- refinement --------------------------------------------------------------------
    refined_samples: int = 1  # model samples per glyph that refinement takes [A font in 15 s]
    coarse_steps: tuple = (10,)  # steps of the 64² stage (12 before the 158 glyphs) [A 158-glyph font in 15 s]
    coarse_sizes: tuple = (64,)  # the image sides of those steps
    fine_steps: tuple = (11,)  # steps of the fine stage, judged at fine_measure² (15 before) [A 158-glyph font in 15 s]
    fine_sizes: tuple = (128,)  # the image sides of those steps
    fine_measure: int = 256  # the side its L1 is judged at (the evaluation's)
    refine_lr: float = 0.002  # Adam's first step size on the outline's points [Refinement that keeps a drawing's structure]
    drift: float = 0.5  # loss weight of the points' mean squared move from where they started
    handle: float = 0.05  # loss weight of curve handles collapsing onto their end points (cusps)
    order_weight: float = 0.03  # loss weight of a curve's handles out of order (no loops) [Refinement that keeps a drawing's structure]
    end_lr: float = 0.1  # the step size falls linearly to this share of lr [Outlines that turn like the design]
    # --- selection ---------------------------------------------------------------------
    fine_margin: float = 1.0  # a source's best goes fine within margin × the glyph's 64² lead + slack [A font in 15 s]
    fine_slack: float = 0.0  # (added to the margin's product)
    pick_margin: float = 1.25  # the winner is among the fine candidates within this of the lead
    pick_slack: float = 0.002  # (added to the margin's product)
    min_ink: float = 0.25  # a winner draws at least this share of the synthesized image's ink
    fallback_l1: float = 0.12  # an intact fall-back may be this far from the image (L1 at 256²) [The letter check of the selection]
    # --- the letter check --------------------------------------------------------------
    near: float = 5.0  # only fonts whose median latent distance is within this say a structure [The letter check of the selection]
    agree: int = 3  # fonts that must share a structure before any is expected
    also: int = 2  # then every structure this many share is allowed
    same_design: float = 0.02  # references' 64² L1 to the first retrieved font under which its structures count
    check_size: int = 256  # side of the renderings structures are read from (the evaluation's)
    speck: int = 20  # pixels at check_size²: smaller ink parts and holes are noise
    check_sheet: int = 64  # outlines rendered at once for the check (their images stay in the cache) [A font in 15 s]
    pairs: MappingProxyType = _frozen(_PAIRS)  # letter: itself less a stroke
    pair_share: float = 0.3  # less ink beyond its partner than this share of the fonts' is the partner
    blob_ratio: float = 1.6  # a stroke thicker than this many times the references' thickest is a blob (a filled counter, a wedge) [A stroke no thicker than the design draws]
    blob_letters: str = "ABab"  # without references, the synthesized images of these letters say the thickest stroke instead [The blob check without references]
    reach: int = 6  # pixels the partner is grown by before the extra ink is counted
    style_range: tuple = (0.6, 1.7)  # the references' turning over the nearest font's, clipped
    turn_neighbours: int = 20  # corpus fonts whose letters turn like the references [Outlines that turn like the design]
    turn_like: float = 0.7  # their share of the log of the expected turning
    # --- retrieval and the target ------------------------------------------------------
    retrieval_size: int = 64  # references are compared with training fonts' glyphs at this side [Retrieval by the references]
    shortlist: int = 128  # fonts nearest in code that are ranked by their references
    retrieval_among: str = "shortlist"  # "shortlist": the fonts nearest in code, ranked by their references; "library": every font ranked so [Retrieval by the references]
    nearest_among: str = "both"  # where the nearest-font candidates come from: "shortlist" (the ranking's), "library" (every font ranked by the references; the target and checks keep the shortlist) or "both" [Nearest-font candidates from the whole library]
    borrow_beyond: bool = False  # the whole library's look-alike (``nearest_among`` "both") lends the glyphs beyond the letters too [Nearest-font candidates from the whole library]
    search_chars: int = 6  # a search of the whole library compares at most this many reference characters (each drawn for every font once, ~1 s and 18 MB) [Retrieval by the references]
    min_monospaced: int = 5  # monospace fonts a map needs before a monospace design is ranked among them
    twin: float = 0.01  # references this close to a training font's are that font's design
    tau: float = 0.003  # softmax temperature of the blend over references' L1 at 64² [Retrieval by the references]
    blend_fonts: int = 8  # retrieved fonts that may take part in the blend
    min_weight: float = 1e-3  # a font with less of the blend's weight is not drawn
    # --- fitting the code, random draws --------------------------------------------------
    fit_steps: int = 60  # Adam steps fitting z to the references [Retrieval by the references]
    fit_lr: float = 0.03  # Adam's step size on z
    fit_reg: float = 1e-3  # pull of z towards μ
    adapt_steps: int = 30  # Adam steps adapting the image decoder to the references (0: off) [Test-time adaptation]
    adapt_lr: float = 3e-4  # its step size (1e-3 over-fits: the letters not given get worse)
    adapt_reg: float = 1.0  # pull of the adapted weights back to the trained ones (× mean squared change)
    adapt_part: str = "net"  # what adapts: "norm" (GroupNorm scales and shifts), "net" (the shared layers), "all"
    random_temperature: float = 0.8  # z ~ N(0, T² I) [Random fonts]
    max_draws: int = 8  # draws of a random seed before the best is taken
    min_letters: float = 0.8  # share of synthesized letters the letter bank must read
    max_empty: float = 0.02  # share of empty glyphs a draw may have
    max_parts: float = 2.0  # mean ink parts per glyph above which a draw is noise
    min_part_px: int = 4  # ink parts smaller than this are not counted
    # --- the named style sliders -------------------------------------------------------
    style_probe_step: float = 0.5  # spreads between the points a slider's reach is walked at [Named style sliders]
    style_break_letters: int = 2  # a slider stops before more of the probe letters gain ink parts or lose holes [Named style sliders]
    style_min_gain: float = 0.05  # … or before a step that moves the named trait less than this (spreads) [Named style sliders]
    style_drift: float = 0.4  # … or before another controlled trait moves more than this (spreads) [Named style sliders]
    style_share: float = 1.0  # … and more than this share of the named trait's own move [Named style sliders]
    # --- spacing and SVG placement -----------------------------------------------------
    margin_em: float = 0.08  # side bearings of a glyph spaced by its ink alone
    empty_em: float = 0.5  # an empty glyph's advance without a style map
    mono_fit: float = 0.96  # a monospace glyph's ink may fill this much of its cell
    max_move_em: float = 0.15  # the most an SVG letter is moved across by its neighbours [SVG references]
    min_neighbours: int = 2  # neighbour fonts that must have a letter for their median to count
    # --- outline engines ---------------------------------------------------------------
    raster_samples: int = 16  # points per cubic in the differentiable rasterizer [Rasterizer]
    raster_softness: float = 0.18  # pixels: the rasterizer's edge to match cairo's antialiasing
    smooth_deg: float = 4.0  # tangents this close are one smooth node
    axis_deg: float = 2.0  # a smooth node's tangent this close to an axis is an extremum
    merge_tol: float = 0.02  # a decoded contour's ends this close are one point
    max_growth: float = 1.5  # overlap removal may not grow the ink by more than this factor
    wiggle: float = 1.5 / 256  # extrema of one axis this close in a trace are a wiggle
    axis_sin: float = 0.03  # a trace's join this near an axis is an extremum there
    corner_deg: float = 35.0  # a trace's joins sharper than this are corners
    trace_tol: float = 1 / 256  # a trace's first simplification tolerance
    trace_max_tol: float = 6 / 256  # its last


DEFAULTS = Settings()


@dataclass(frozen=True)
class Limits:
    """The ranges a person may ask for."""

    max_samples: int = 64  # model samples per glyph (the app's slider)
    max_temperature: float = 3.0  # sampling temperatures beyond are untested
    max_k_nearest: int = 10  # nearest fonts in the pool
    max_seed: int = 2 ** 32 - 1  # seeds are 32-bit
    max_fit_steps: int = 1000  # steps fitting the code to the references
    max_references: int = 8  # the most reference glyphs the encoder reads
    max_name: int = 64  # characters of a family name
    max_text: int = 2000  # characters of text set in a generated font (the type tester)
    max_word: int = 64  # characters of a live-preview word
    kept_pairs: int = 16  # interpolation pairs whose matched outlines the studio keeps for the live slider
    style_reach: float = 2.5  # a named style slider's reach either way, in spreads of the library's trait


LIMITS = Limits()


@dataclass(frozen=True)
class Files:
    """What the written fonts and folders must obey: formats and file systems, no tuning."""

    max_family: int = 31  # Windows' limit on name ID 1 (fontbakery's name/family_and_style_max_length)
    family_budget: int = 24  # a default family leaves room in ID 1 for a style word such as " SemiBold"
    need_bytes: int = 16 * 1024 * 1024  # free space a result needs (a 75-glyph folder takes 1.5 MB)
    deepest: int = 64  # the longest path a result holds below its folder (font.ufo/glyphs/<name>.glif)
    legacy_age: float = 3600.0  # seconds after which a temporary folder of a run that named no pid is stale
    style_map_text: int = 120  # characters of a licence text a style map keeps (``model.data.style_map_build``)


FORMATS = Files()
