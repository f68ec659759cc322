"""The HTML and Markdown the page shows: pure functions of the model's results (a
``model.synthesis.studio.Result``, the previews of ``model.report.preview``), no state and
no Gradio. Class names are styled by ``app.css``."""
from __future__ import annotations

import html
import json

from model.outline.charset import GROUPS, LETTERS
from model.report import preview as P
from model.synthesis import fontmeta

_TITLE = ('<div class="dvf-title"><h1>DeepVecFont studio</h1><p>Few-shot vector fonts: give a few '
          '{given}, get all {whole} as images and as vector glyphs, refined and ready to install. Browse '
          'the style map, blend two fonts, or draw a new one at random.</p></div>')
NO_MAP = "<p>No style map: run <code>python -m model.data.style_map</code>.</p>"
SECTION_CURRENT = '<div class="dvf-section">The current font</div>'
NO_FONT = '<div class="dvf-empty">No font yet.</div>'
NO_INTERPOLATION = '<div class="dvf-empty">Choose A and B, then drag λ.</div>'
NO_STYLE = '<div class="dvf-empty">Choose a font, then move a slider: weight, width, slant, contrast, x-height, serif.</div>'
NO_PLACEMENT = ('<div class="dvf-empty">Upload SVG glyphs to see them as the model will read them, on the '
                'baseline with the x-height and cap-height guides.</div>')
NO_TESTER = '<div class="dvf-empty">Generate a font to see your text set in it.</div>'
READY = "Ready. Upload reference glyphs below, or click a point on the map."

_LEGEND = ('<div class="dvf-grid-legend">each {what}: <b>synthesized image</b> · <b>raw vector glyph</b>, one '
           'colour per drawing command · <b>refined glyph</b> and where it came from (model sample, nearest '
           'training font, traced image)')


def set_words(chars: str) -> str:
    """What a checkpoint's set is called on the page: "52 letters", or with the rest,
    "52 letters, 10 digits and 13 marks"."""
    words = {"letters": "letters", "digits": "digits", "punctuation": "marks"}
    parts = [f"{n} {words[g]}" for g, members in GROUPS if (n := sum(c in members for c in chars))]
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def title(chars: str = LETTERS) -> str:
    """The page's heading, naming what the checkpoint draws."""
    if chars == LETTERS:
        return _TITLE.format(given="letters", whole="52")
    return _TITLE.format(given="characters", whole=f"{len(chars)} ({set_words(chars)})")


TITLE = title()


def problem(message: str) -> str:
    """What a preview shows in place of itself when it cannot be drawn (the message may
    quote what a client sent: escaped)."""
    return f'<div class="dvf-empty">⚠️ {html.escape(message)}</div>'


def not_done(message: str) -> str:
    """The status line of a refused input."""
    return f"⚠️ **Not done:** {message}"


def placement(svg: str, notes: list) -> str:
    """The SVG references on the canvas (``model.report.preview.placement_svg``) and how each
    was placed (the notes name the files a client sent: escaped)."""
    items = "".join(f"<li>{html.escape(n)}</li>" for n in notes)
    return (f'<div class="dvf-placement-view"><div class="dvf-placement-glyphs">{svg}</div>'
            f'<ul class="dvf-placement-notes">{items}</ul></div>')


def startup_status(warnings) -> str:
    return " ".join(f"⚠️ {w}." for w in warnings) or READY


def _cell(res, i: int, c: str, images, refs: set, refining: bool) -> str:
    is_ref, shown = c in refs, html.escape(c)
    chosen = res.pool[c][res.choice[c]] if not refining and c in res.choice else None
    refined = '<div class="dvf-wait">refining…</div>' if refining else P.glyph_svg(res.final.get(c) or [], 72)
    src = ""
    if chosen is not None:
        src = (f'<em class="dvf-src dvf-src-{chosen.source}" title="{html.escape(chosen.detail)}">'
               f'{html.escape(chosen.source)}</em>')
    return (f'<div class="dvf-cell{" dvf-ref" if is_ref else ""}" data-char="{shown}" data-source="'
            f'{chosen.source if chosen is not None else ""}">'
            f'<div class="dvf-cell-head"><b>{shown}</b>{"<span>reference</span>" if is_ref else ""}{src}</div>'
            f'<div class="dvf-panels"><img alt="synthesized {shown}" '
            f'src="{P.data_uri(P.image_png(images[i], 96))}"/>'
            f'{P.command_svg(res.raw.get(c) or [], 72)}{refined}</div></div>')


def grid(res, refining: bool = False) -> str:
    """Every glyph of the result (``res.chars``, the checkpoint's set: the 52 letters, then
    any digits and marks it draws), in slot order: synthesized image, raw glyph, refined
    glyph (or a wait mark) and its source."""
    images = res.images256 if res.images256 is not None else res.images64
    refs = set(res.references)
    cells = "".join(_cell(res, i, c, images, refs, refining) for i, c in enumerate(res.chars))  # i: c's slot
    legend = _LEGEND.format(what="letter" if res.chars == LETTERS else "glyph")
    return legend + (' (refining…)' if refining else '') + '</div><div class="dvf-grid">' + cells + "</div>"


# how the licence switch (``Settings.licences``) read to the person
POLICY_WORDS = {"ofl": "glyphs borrowed only from fonts it may ship under the OFL",
                "any": "glyphs borrowed from fonts of any licence"}


def licence_line(res) -> str:
    """The licence the font as it stands can be shipped under, said plainly, and the policy
    its glyphs were borrowed under (Markdown, one line)."""
    prov = fontmeta.provenance(res)
    policy = getattr(res, "licence_policy", None) or "ofl"
    return f"Licence: **{html.escape(prov['license_name'])}** ({POLICY_WORDS.get(policy, policy)})."


def info(name: str, source: str, res, family: str | None = None) -> str:
    """The current font's heading (Markdown): where it came from, the family its files carry,
    its licence, timing, nearest training fonts."""
    by_refs = res.retrieval is not None and res.retrieval.by == "references"
    near = ", ".join(f"**{n}** ({d:.4f})" if by_refs else f"**{n}** ({d:.2f})" for n, d in res.closest) or "—"
    refs = " ".join(res.references) if res.references else "none (its own code)"
    secs = res.seconds
    timing = f"{secs.get('total', 0):.1f} s" + (f" (refinement {secs['refine']:.1f} s)" if secs.get("refine") else "")
    named = [f"font name **{html.escape(fontmeta.font_family(family))}**"] if family else []
    lines = [f"### {name}", f"{source} · references: {refs} · {timing}", " · ".join(named + [licence_line(res)]),
             (f"**closest existing fonts** (L1 of your references to their same letters): {near}" if by_refs
                 else f"**3 nearest training fonts:** {near}")]
    # the licence notices follow the glyphs chosen now (a switch to a nearest font's glyph adds one)
    notices = fontmeta.provenance(res)["notes"]
    notes = [n for n in res.notes if not n.startswith(fontmeta.LICENCE_NOTE)]
    if notices:
        lines.append("⚠️ **Licence notice** — " + " · ".join(html.escape(n) for n in notices))
    if notes:
        lines.append("<small>" + " · ".join(notes[:6]) + "</small>")
    return "\n\n".join(lines)


def tester(res, text: str) -> str:
    """The type tester: ``text`` set in the font of ``res`` (None: no font yet)."""
    if res is None:
        return NO_TESTER
    # the drawn glyphs and those the written font composes from them (é, ı, the combining marks)
    ts = P.typeset({**res.composed, **res.final}, {**res.composed_advances, **res.advances}, text or "", em=44,
                   max_width_em=24)
    note = (f'<div class="dvf-note">not in the font (shown as boxes): {" ".join(ts.missing)}</div>'
            if ts.missing else "")
    return f'<div class="dvf-tester">{ts.svg}</div>{note}'


def live_preview(t: float, sheet: str, line_svg: str | None = None) -> str:
    """The λ slider's view: an optional typeset word above the preview sheet."""
    line = f'<div class="dvf-tester">{line_svg}</div>' if line_svg is not None else ""
    return (f'<div class="dvf-live" data-t="{t:.3f}"><div class="dvf-live-head">λ = {t:.2f} · '
            f'synthesized image | raw vector glyph (greedy, unrefined)</div>{line}{sheet}</div>')


def _stopped(why: str) -> str:
    """Why a style slider stopped short (``model.synthesis.styling``), in plain words."""
    if why.startswith("couples:"):
        return f"beyond, it changes the {why.split(':', 1)[1].replace('_', '-')} too"
    return {"edge": "the library's edge", "breaks": "beyond, the letters break",
            "stalls": "beyond, the letters stop changing"}.get(why, why)


def style_preview(base: str, amounts: dict, moved: dict, sheet: str, line_svg: str | None = None,
                  held: dict | None = None) -> str:
    """The style sliders' view: what the sliders ask and how far each went (a slider stops at
    the edge of the library's range, or where the font's letters break: ``held``), the word set
    in the traced glyphs, the sheet."""
    held = held or {}
    asked = ", ".join(f"{k} {v:+.1f}" + (f" (stopped at {moved[k]:+.1f}: {_stopped(held.get(k, 'edge'))})"
                                       if abs(moved.get(k, 0.0) - v) > 0.05 else "") for k, v in amounts.items())
    line = f'<div class="dvf-tester">{line_svg}</div>' if line_svg is not None else ""
    return (f'<div class="dvf-live dvf-style" data-moved="{html.escape(json.dumps(moved), quote=True)}">'
            f'<div class="dvf-live-head">{html.escape(base)} · {html.escape(asked) if asked else "as it is"} · '
            f'synthesized image | its quick trace (unrefined)</div>{line}{sheet}</div>')


def strip(svg: str) -> str:
    return f'<div class="dvf-strip-wrap">{svg}</div>'


NO_INSPECTOR = '<div class="dvf-empty">Pick a glyph above to see it large, its commands and points, and its candidates.</div>'


def inspector(res, char: str, l1s: list) -> str:
    """One glyph large — its synthesized image, the chosen raw outline and the final one with
    every drawing command coloured and its points — and every candidate of its pool as a
    thumbnail with its number, source and ``l1s`` (one unit for all: L1 at 64² to the
    synthesized image)."""
    i = res.chars.index(char)
    images = res.images256 if res.images256 is not None else res.images64
    chosen = res.choice.get(char)
    thumbs = []
    for k, (cand, l1) in enumerate(zip(res.pool.get(char, []), l1s)):
        mark = " dvf-chosen" if k == chosen else ""
        thumbs.append(f'<figure class="dvf-thumb{mark}" data-index="{k}" title="{html.escape(cand.label())}">'
                      f'{P.glyph_svg(cand.outline or [], 64, guides=False)}<figcaption>{k + 1} · '
                      f'{html.escape(cand.source)} · {l1:.4f}</figcaption></figure>')
    shown = html.escape(char)
    return (f'<div class="dvf-inspector" data-char="{shown}"><div class="dvf-inspect-big">'
            f'<figure><img alt="synthesized {shown}" src="{P.data_uri(P.image_png(images[i], 240))}"/>'
            f'<figcaption>synthesized</figcaption></figure>'
            f'<figure>{P.command_svg(res.raw.get(char) or [], 240)}<figcaption>raw: each command a colour, '
            f'points filled, handles hollow</figcaption></figure>'
            f'<figure>{P.command_svg(res.final.get(char) or [], 240)}<figcaption>final</figcaption></figure></div>'
            f'<div class="dvf-inspect-head">Candidates for <b>{shown}</b> (number · source · L1 at 64² to the '
            f'synthesized image; the chosen one framed; click one to pick it)</div><div class="dvf-thumbs">{"".join(thumbs)}</div></div>')


def candidate_label(i: int, cand, chosen: bool, l1: float) -> str:
    """One entry of a glyph's candidate list: number, source, ``l1`` (the inspector's one unit
    for all: L1 at 64² to the synthesized image), commands."""
    return f"{i + 1}. {cand.label()} · L1 {l1:.4f} · {cand.commands} commands{' · chosen' if chosen else ''}"


NO_HISTORY = '<div class="dvf-note">The fonts you make in this session are kept here to go back to.</div>'


def history(kept: list, current: str | None) -> str:
    """The session's fonts, newest first (``session.kept``): each its name and its A a g, the one
    on screen framed; a click puts a font back on screen."""
    if not kept:
        return NO_HISTORY
    cards = []
    for k in kept:
        res, name = k["result"], k["name"]
        letters = "".join(P.glyph_svg(res.final.get(c) or [], 40, guides=False) for c in "Aag" if c in res.chars)
        mark = " dvf-chosen" if name == current else ""
        cards.append(f'<figure class="dvf-kept{mark}" data-name="{html.escape(name)}" title="show {html.escape(name)}'
                     f' again"><div class="dvf-kept-letters">{letters}</div><figcaption>{html.escape(name)}</figcaption></figure>')
    return (f'<div class="dvf-inspect-head">This session\'s fonts (newest first; click one to show it again)</div>'
            f'<div class="dvf-thumbs">{"".join(cards)}</div>')
