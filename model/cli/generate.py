"""Generation: from references (a font file or SVG glyphs), from two fonts (interpolation) or
from a seed (random sampling) to a whole alphabet — every character the checkpoint draws (the
52 letters; a checkpoint of the wider set adds the digits and punctuation) — refined and
exported as installable fonts.

    python -m model.generate few-shot --font FILE [--chars ABab] --out DIR
    python -m model.generate few-shot --svg A_.svg a.svg … [--chars Aa] [--svg-scale 1]
                                      [--svg-shift 0] --out DIR
    python -m model.generate interpolate --a FONT --b FONT [--t 0.5] --out DIR
    python -m model.generate random [--seed N] [--temperature T] --out DIR
    common: [--checkpoint assets/deepvecfont.pt] [--style-map assets/style_map.npz]
            [--samples 20] [--no-refine] [--no-letter-check] [--family FAMILY] [--seed N]
            [--sources model,nearest,trace] [--k-nearest 1] [--compactness 0.005]
            [--licences ofl|any]

``--family`` (``--name`` is the same) names the font: letters, digits and spaces, at most 31
characters; by default "<reference family> DVF", "Drawn <code> DVF" for SVG references,
"DejaVu Sans x Serif 50" for an interpolation, "Random 7" for a random draw
(``model.synthesis.fontmeta``). ``--licences``: "ofl" (the default) lends glyphs only from fonts
whose licence lets the result ship under the OFL-1.1; "any" from every font, the font's licence
then the strictest one used (``docs/licences.md``); the candidate sources, the target and the
letter check's fall-back take glyphs from allowed fonts only (``Settings.licences``).

FONT in ``interpolate`` is a font's name on the style map or a font file. Every command
writes the output contract's folder (``docs/glyph-canvas.md``): ``svg/`` (refined glyphs),
``raw/`` (the best-scoring unrefined candidates), ``font.otf`` and ``summary.json`` (with,
per glyph, the winning candidate's source, its L1 to the synthesized image before and after
refinement and its command count, and the whole candidate pool), plus ``font.ttf``,
``font.woff2``, ``font.ufo/``, ``svg-em/`` and ``PROVENANCE.txt`` (``model.outline.fontfiles``).

This module is the argument parser only: the design comes from ``Studio.design``, the font
from ``Studio.make_font`` with the ``Settings`` the options name, the folder from
``Studio.write`` (``model.synthesis.output``). A bad input is one line on stderr, exit 2.
"""
from __future__ import annotations

import argparse
import os
import sys

import numpy as np
import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP, cpu_threads
from model.data.licences import DEFAULT_POLICY, POLICIES
from model.outline.files import MAX_FONT_BYTES, regular_file
from model.outline.fonts import open_font
from model.outline.glyph import GlyphError
from model.outline.svg import DEFAULT_MAX_BYTES
from model.outline.svg.placement import SCALE_RANGE, SHIFT_RANGE_EM
from model.synthesis.limits import check_generation, check_int, check_range, check_temperature
from model.synthesis import fontmeta
from model.synthesis.output import check_out, font_warnings
from model.synthesis.references import check_chars
from model.synthesis.settings import DEFAULTS, LIMITS
from model.synthesis.sources import check_names
from model.synthesis.studio import Studio, options

FIT_STEPS, RANDOM_TEMPERATURE = DEFAULTS.fit_steps, DEFAULTS.random_temperature


NEAREST_KEYS = {"types", "glyph_commands", "rows", "names", "char_commands"}


class _Parser(argparse.ArgumentParser):
    """argparse with its errors on one line (``error: …``), exit code 2, no usage block."""

    def error(self, message):
        print(f"error: {' '.join(message.split())}", file=sys.stderr)
        sys.exit(2)


def _common(sp):
    sp.add_argument("--out", required=True)
    sp.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    sp.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    sp.add_argument("--samples", type=int, default=DEFAULTS.samples, help="candidates per glyph (N_s)")
    sp.add_argument("--no-refine", action="store_true")
    sp.add_argument("--no-letter-check", action="store_true",
                    help="choose each glyph by L1 alone, not first among the candidates that keep their letter's "
                         "structure (a Q's tail, an i's dot, a J in one piece)")
    sp.add_argument("--regenerate-references", action="store_true",
                    help="draw the reference glyphs with the model too, instead of keeping them as given")
    sp.add_argument("--family", "--name", dest="family", default=None,
                    help="family name of the fonts (letters, digits and spaces, at most 31 characters)")
    sp.add_argument("--licences", default=DEFAULT_POLICY, choices=POLICIES,
                    help="the licence policy of borrowed glyphs (docs/licences.md): ofl, the default, only fonts "
                         "whose licence lets the result ship under the OFL-1.1; any: every font, the result under "
                         "the strictest licence used")
    sp.add_argument("--seed", type=int, default=DEFAULTS.seed)
    sp.add_argument("--seq-temperature", type=float, default=DEFAULTS.seq_temperature)
    sp.add_argument("--sources", default=",".join(DEFAULTS.sources),
                    help="candidate sources for refinement, of model,nearest,trace (the paper's own "
                         "setting: --sources model --compactness 0)")
    sp.add_argument("--k-nearest", type=int, default=DEFAULTS.k_nearest, help="nearest training fonts in the pool")
    sp.add_argument("--compactness", type=float, default=DEFAULTS.compactness,
                    help="selection weight of commands over the letter's budget")
    sp.add_argument("--nearest", default=DEFAULT_NEAREST, help="the nearest-font outline asset")


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="python -m model.generate", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True, parser_class=_Parser)
    f = sub.add_parser("few-shot", help="from reference glyphs")
    f.add_argument("--font")
    f.add_argument("--svg", nargs="+")
    f.add_argument("--chars", default=None)
    f.add_argument("--svg-scale", type=float, default=1.0, metavar="S",
                   help=f"correct the SVG files' placement: × their size ({SCALE_RANGE[0]:g}–{SCALE_RANGE[1]:g})")
    f.add_argument("--svg-shift", type=float, default=0.0, metavar="EM",
                   help=f"correct the SVG files' placement: move them up by EM ({SHIFT_RANGE_EM[0]:g} to "
                        f"{SHIFT_RANGE_EM[1]:g}; negative: down)")
    f.add_argument("--fit-steps", type=int, default=FIT_STEPS,
                   help=f"Adam steps fitting the code to the references (default {FIT_STEPS}; 0: the encoder's z = μ)")
    _common(f)
    i = sub.add_parser("interpolate", help="between two fonts")
    i.add_argument("--a", required=True)
    i.add_argument("--b", required=True)
    i.add_argument("--t", type=float, default=0.5)
    _common(i)
    r = sub.add_parser("random", help="a new font from the latent prior")
    r.add_argument("--temperature", type=float, default=RANDOM_TEMPERATURE,
                   help=f"scale of the latent draw (1 = N(0, I); default {RANDOM_TEMPERATURE})")
    _common(r)
    # what one command does not ask for, the design does not use
    p.set_defaults(font=None, svg=None, chars=None, a=None, b=None, t=0.5, temperature=RANDOM_TEMPERATURE,
                   fit_steps=FIT_STEPS, svg_scale=1.0, svg_shift=0.0)
    return p


def check_nearest(path: str) -> None:
    """``--nearest`` names a nearest-outline asset (``model.data.nearest``): a regular .npz
    holding its arrays. GlyphError("options") otherwise (the file is not read further here)."""
    regular_file(path, "--nearest")
    try:
        with np.load(path, allow_pickle=False) as f:
            keys = set(f.files)
    except Exception as e:  # zipfile, numpy: not an .npz
        raise GlyphError("options", f"--nearest {path}: not a nearest-outline asset ({type(e).__name__})") from None
    if not NEAREST_KEYS <= keys or not ({"coords_zz", "coords_xy", "coords"} & keys):
        raise GlyphError("options", f"--nearest {path}: not a nearest-outline asset (it lacks "
                                    f"{', '.join(sorted(NEAREST_KEYS - keys)) or 'its coordinates'})")


def check(a) -> None:
    """Everything that can be judged without the model, before it loads: the output folder,
    every number, the family name, the reference characters and the files named."""
    check_out(a.out)
    a.family = fontmeta.check_family(a.family)
    check_generation(a.samples, a.seq_temperature, a.k_nearest, a.compactness, a.seed, a.family)
    check_int(a.fit_steps, "--fit-steps", 0, LIMITS.max_fit_steps)
    check_names(a.sources)
    if a.cmd == "few-shot":
        if a.chars is not None:
            if not a.chars.strip():
                raise GlyphError("references", "--chars is empty: name 1 to 8 reference characters, e.g. ABab")
            check_chars(a.chars)
        for path in ([a.font] if a.font else []):
            regular_file(path, "--font", MAX_FONT_BYTES)
        for path in a.svg or []:
            regular_file(path, "--svg", DEFAULT_MAX_BYTES)
        if (a.svg_scale, a.svg_shift) != (1.0, 0.0) and not a.svg:
            raise GlyphError("options", "--svg-scale and --svg-shift correct the placement of --svg files")
        check_range(a.svg_scale, "--svg-scale", *SCALE_RANGE)
        check_range(a.svg_shift, "--svg-shift", *SHIFT_RANGE_EM)
    elif a.cmd == "interpolate":
        check_range(a.t, "--t", 0.0, 1.0)
    else:
        check_temperature(a.temperature)
    for flag, path in (("--checkpoint", a.checkpoint), ("--style-map", a.style_map)):
        if path:
            regular_file(path, flag)
    if a.nearest and (a.nearest != DEFAULT_NEAREST or os.path.exists(a.nearest)):
        check_nearest(a.nearest)


def _shown(font: str) -> str:
    """An interpolation input as its family names it: a font file's full name, else the name given."""
    if font and os.path.isfile(font):
        try:
            return open_font(font)[0].metadata.get("full_name") or os.path.basename(font)
        except GlyphError:
            return os.path.splitext(os.path.basename(font))[0]
    return font or ""


def default_family(a, d) -> str:
    """The family a command's font takes when ``--family`` is not given (``fontmeta``)."""
    if a.cmd == "interpolate":
        return fontmeta.interpolation_family(_shown(a.a), _shown(a.b), a.t)
    if a.cmd == "random":
        return fontmeta.random_family(a.seed, a.temperature)
    return d.name


def main(argv=None):
    a = parser().parse_args(argv)
    logged = []
    try:
        check(a)
        torch.set_num_threads(cpu_threads())
        with font_warnings(logged):  # fontTools' warnings on a damaged reference go into the notes
            studio = Studio(a.checkpoint, a.style_map, nearest=a.nearest)
            d = studio.design(a.cmd, font=a.font, svg=a.svg, chars=a.chars, a=a.a, b=a.b, t=a.t, seed=a.seed,
                              temperature=a.temperature, fit_steps=a.fit_steps, svg_scale=a.svg_scale,
                              svg_shift=a.svg_shift)
            settings = options(samples=a.samples, seed=a.seed, temperature=a.seq_temperature,
                               sources=[s.strip() for s in a.sources.split(",") if s.strip()], k_nearest=a.k_nearest,
                               compactness=a.compactness, keep_references=not a.regenerate_references,
                               check_letters=not a.no_letter_check, licences=a.licences)
            res = studio.make_font(d, settings, refine=not a.no_refine)
            family = a.family or default_family(a, d)
        res.notes += [f"fontTools: {m}" for m in logged]
        studio.write(res, a.out, family, d.extra)
    except (GlyphError, OSError) as e:
        print(f"error: {' '.join(str(e).split())}", file=sys.stderr)
        return 2
    print(f"wrote {a.out}: {len(res.final)} glyphs, font.otf ({res.seconds['total']:.1f} s)")
    for note in res.notes:
        print(f"note: {note}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
