"""The page's callbacks: each turns the page's inputs into calls of ``Studio`` or
``model.report.preview`` and formats what comes back with ``app.html``. A font is made through
the command line's door: ``Studio.design`` (or ``Studio.interpolation`` for the session's own
fonts, ``Design`` for a code re-drawn), then ``Studio.font_stages``, whose raw font is shown
before the refined one.

A callback that updates only some of its outputs returns (or yields) a dict keyed by the
output's name in ``app.layout`` ("status", "grid", …); the layout maps the names to its
components. A refused input updates only "status" (and warns): results on screen stay.
Every input is checked (``app.checks``: lengths, numbers, names) before any work starts:
the API reaches these callbacks without the page's own limits.
"""
from __future__ import annotations

import os
import time

import gradio as gr

import numpy as np

from model.outline.charset import LETTERS
from model.outline.glyph import render_outlines
from model.report import preview as P
from model.synthesis.settings import DEFAULTS, LIMITS
from model.synthesis.studio import Design, options

from . import checks, html, private, session
from .downloads import Downloads
from .fonts import GENERATED, Fonts
from .lane import Busy, Lane, queued_words

TARGETS = ["selection only", "interpolation A", "interpolation B"]  # what a click on the map sets
STRIP_STEPS = 7
STRIP_TEXT = "Hamburg"
STYLE_TEXT = "Hamburgefonstiv"  # the style preview's word when none is typed
STYLE_REACH = LIMITS.style_reach
REGENERATE = "the regenerate checkbox"  # few-shot's "regenerate my reference glyphs too", as a refusal names it
NAVIGATION_KEYS = {"ArrowUp", "ArrowDown", "ArrowLeft", "ArrowRight", "Enter", "Escape", "Tab", "Home", "End",
                   "PageUp", "PageDown", "Shift", "Control", "Alt", "Meta"}


def _guarded(gen, uploads=(), lane=None, state=None):
    """Run a generating callback; a refusal becomes a warning and a status line. ``lane``: the
    session's place in the generation line (``app.lane``) is given up however it ends."""
    try:
        yield from gen
    except Exception as e:  # noqa: BLE001 — the server stays up whatever an input does
        msg = checks.without_folders(checks.message(e), uploads)
        gr.Warning(msg)
        yield {"status": html.not_done(msg)}
    finally:
        if lane is not None and state:
            lane.finish(state["id"])


def _naming(family, licences) -> tuple:
    """The "Font name" field and the licence switch, checked: (family or None, policy)."""
    return checks.family(family), checks.licences(licences)


def _word_chars(word: str, chars: str) -> str:
    """The distinct characters of ``word`` that the checkpoint draws (``chars``), in order;
    none: the 52 letters."""
    seen = []
    for c in word or "":
        if c in chars and c not in seen:
            seen.append(c)
    return "".join(seen) or LETTERS


def _own_inputs(ledger, paths, who):
    """Refuse an input file this client did not upload itself (``app.private``)."""
    for p in paths:
        if p and not ledger.may_use(p, who):
            raise checks.Refused(f"{os.path.basename(str(p))} was not uploaded in this session: upload the file again")


class Generate:
    """The callbacks that make fonts, switch their glyphs and preview interpolations."""

    def __init__(self, studio, fonts: Fonts, downloads: Downloads, ledger: private.Ledger | None = None,
                 lane: Lane | None = None):
        self.studio, self.fonts, self.downloads = studio, fonts, downloads
        self.ledger = ledger or private.Ledger(downloads.work, downloads.max_age_s)
        self.lane = lane or Lane()

    def admit(self, state):
        """A generating button's click, first: one font at a time per session (``app.lane``)."""
        if not state:
            return html.not_done("the page lost its session: reload it")
        try:
            ahead, estimate = self.lane.admit(state["id"])
        except Busy as e:
            raise gr.Error(str(e)[0].upper() + str(e)[1:] + ".") from None
        return queued_words(ahead, estimate)

    # ------------------------------------------------------------------ endpoints that make a font
    # settings = (refine, seed, samples, text), the last the type tester's

    def fewshot_svg(self, files, chars, refine, seed, samples, text, regenerate=False, scale=1.0, shift=0.0,
                    family=None, licences=None, state=None, request: gr.Request = None, progress=gr.Progress()):
        """``scale``, ``shift``: the placement the person confirmed in the preview
        (``svg_placement``)."""
        paths = [checks.upload_path(f, str(f)) for f in (files or [])]
        who = private.owner(request)

        def run():
            settings, naming = checks.settings(refine, seed, samples, text), _naming(family, licences)
            keep = not checks.flag(regenerate, REGENERATE)
            _own_inputs(self.ledger, paths, who)
            checks.svg_files(paths)
            d = self.studio.design("few-shot", svg=paths, chars=checks.letters_per_file(chars, len(paths)),
                                   svg_scale=scale, svg_shift=shift)
            d.extra["references_from"] = "svg"
            yield from self._generate(state, d, "Few-shot (SVG)", f"{len(paths)} SVG file(s)", settings, progress,
                                      keep_references=keep, naming=naming, who=who)

        yield from _guarded(run(), paths, self.lane, state)

    def svg_placement(self, files, chars, scale=1.0, shift=0.0, request: gr.Request = None):
        """The SVG files as the model will read them, on the canvas with the guides, and the
        notes on how each was placed; nothing uploaded: the hint; a bad file: why."""
        paths = [checks.upload_path(f, str(f)) for f in (files or [])]
        if not paths:
            return html.NO_PLACEMENT
        try:
            _own_inputs(self.ledger, paths, private.owner(request))
            checks.svg_files(paths)
            refs = self.studio.references_from_svg(paths, checks.letters_per_file(chars, len(paths)), scale, shift)
        except Exception as e:  # noqa: BLE001 — a file that cannot be read is said, not raised
            return html.problem(checks.without_folders(checks.message(e), paths))
        return html.placement(P.placement_svg(refs.outlines, refs.advances, refs.chars), refs.notes)

    def fewshot_font(self, file, chars, refine, seed, samples, text, regenerate=False, family=None, licences=None,
                     state=None, request: gr.Request = None, progress=gr.Progress()):
        path = checks.upload_path(file)
        who = private.owner(request)

        def run():
            settings, naming = checks.settings(refine, seed, samples, text), _naming(family, licences)
            keep = not checks.flag(regenerate, REGENERATE)
            checks.font_file(path)
            _own_inputs(self.ledger, [path], who)
            yield from self._from_font(path, os.path.basename(path), chars, settings, state, progress, keep, naming,
                                       who)

        yield from _guarded(run(), [path], self.lane, state)

    def fewshot_example(self, example, chars, refine, seed, samples, text, regenerate=False, family=None,
                        licences=None, state=None, request: gr.Request = None, progress=gr.Progress()):
        def run():
            settings, naming = checks.settings(refine, seed, samples, text), _naming(family, licences)
            keep = not checks.flag(regenerate, REGENERATE)
            if not isinstance(example, str) or example not in self.fonts.examples:
                raise checks.Refused(f"no example font named {checks.quoted(example)}")
            yield from self._from_font(self.fonts.examples[example], example, chars, settings, state, progress,
                                       keep, naming, private.owner(request))

        yield from _guarded(run(), (), self.lane, state)

    def _from_font(self, path, label, ticked, settings, state, progress, keep_references=True, naming=(None, None),
                   who=None):
        d = self.studio.design("few-shot", font=path, chars=checks.ticked_letters(ticked, self.studio.chars))
        d.extra["references_from"] = label
        yield from self._generate(state, d, f"Few-shot ({d.refs.source})", label, settings, progress,
                                  keep_references=keep_references, naming=naming, who=who)

    def reconstruct(self, font, refine, seed, samples, text, family=None, licences=None, state=None,
                    request: gr.Request = None, progress=gr.Progress()):
        def run():
            settings, naming = checks.settings(refine, seed, samples, text), _naming(family, licences)
            z = self.fonts.latent(font, state)
            short = font[len(GENERATED):] if font.startswith(GENERATED) else font
            d = Design(z, None, f"{short} DVF", {"reconstruct": short})
            yield from self._generate(state, d, f"{short} (re-drawn)", "its code on the style map", settings,
                                      progress, naming=naming, who=private.owner(request))

        yield from _guarded(run(), (), self.lane, state)

    def interpolate(self, a, b, t, refine, seed, samples, text, family=None, licences=None, state=None,
                    request: gr.Request = None, progress=gr.Progress()):
        def run():
            settings, t_ = checks.settings(refine, seed, samples, text), checks.mix(t)
            naming = _naming(family, licences)
            d = self.studio.interpolation(self.fonts.latent(a, state), self.fonts.latent(b, state), t_, a, b)
            yield from self._generate(state, d, f"Interpolation λ={t_:.2f}", f"{a} → {b}", settings, progress,
                                      naming=naming, who=private.owner(request))

        yield from _guarded(run(), (), self.lane, state)

    def random_font(self, seed, temperature, refine, samples, text, family=None, licences=None, state=None,
                    request: gr.Request = None, progress=gr.Progress()):
        """The seed draws both the code and the glyph samples, as the CLI's --seed."""
        def run():
            settings, temp = checks.settings(refine, seed, samples, text), checks.temperature(temperature)
            naming = _naming(family, licences)
            s = settings[1]
            d = self.studio.design("random", seed=s, temperature=temp)
            yield from self._generate(state, d, f"Random seed {s} T={temp:g}", "the latent prior", settings,
                                      progress, naming=naming, who=private.owner(request))

        yield from _guarded(run(), (), self.lane, state)

    def styled(self, base, weight, width, slant, contrast, x_height, serif, refine, seed, samples, text,
               family=None, licences=None, state=None, request: gr.Request = None, progress=gr.Progress()):
        """A font with the named style sliders moved from ``base`` (a map font or one of the
        session's)."""
        def run():
            settings, naming = checks.settings(refine, seed, samples, text), _naming(family, licences)
            z0, amounts, short = _styled_code(self.studio, self.fonts, base, (weight, width, slant, contrast, x_height, serif), state)
            styled = self.studio.styler.styled(z0, amounts)
            said = ", ".join(f"{k} {v:+.1f}" + (f" (stopped at {styled.moved[k]:+.1f})" if k in styled.held else "")
                             for k, v in amounts.items()) or "as it is"
            d = Design(styled.z, None, f"{short} Styled DVF", {"styled": short, "sliders": amounts,
                                                                "moved": styled.moved})
            yield from self._generate(state, d, f"{short} ({said})", f"{short}, style sliders", settings, progress,
                                      naming=naming, who=private.owner(request))

        yield from _guarded(run(), (), self.lane, state)

    def _generate(self, state, d: Design, name, source, settings, progress, keep_references=True,
                  naming=(None, None), who=None):
        """Raw glyphs first (shown at once), then refinement with progress, then the downloads.
        ``settings``: as ``checks.settings`` returns them; ``keep_references``: the user's
        reference glyphs come back as given (False: drawn anew, the app's checkbox);
        ``naming``: (family, licence policy) as ``_naming`` returns them — no family: the
        design's own name, the command line's default; ``who``: the owner the files are for
        (``app.private``; None: a direct call)."""
        refine, seed, samples, text = settings
        family, policy = naming
        extra = d.extra
        state, name = session.numbered(state, name)
        t0 = time.perf_counter()
        self.lane.begin(state["id"])
        progress(0.05, desc="drawing glyphs")
        stages = self.studio.font_stages(d, options(samples=samples, seed=seed, keep_references=keep_references,
                                                    licences=policy),
                                         refine, progress=lambda f: progress(f, desc="refining glyphs"))
        res = next(stages)
        state = session.with_font(state, name, d.z, self.fonts.place(d.z), res, source, extra, family or d.name)
        if refine:
            out = self._shown(state, text, refining=True,
                              status=f"Raw glyphs of **{name}** shown; refining the vectors…")
            out["download"] = gr.update(visible=False)  # the zip on show is the previous font's
            yield out
            res = next(stages)  # the same result, refined in place
        progress(0.98, desc="writing the font and the zip")
        files = self._written(state, who)
        if refine:  # the line's estimate is of whole refined fonts
            self.lane.finish(state["id"], time.perf_counter() - t0)
        done = "refined" if refine else "raw, unrefined"
        yield self._shown(state, text, files=files,
                          status=f"Generated **{name}** ({done}) in {time.perf_counter() - t0:.1f} s. "
                                 f"{html.licence_line(res)}")

    def _written(self, state, who) -> list:
        """The session's current font written (zip, font.otf, contact sheet), its files the owner's."""
        cur = session.current(state)
        files = self.downloads.write(self.studio, cur["result"], cur["name"], cur["extra"], state["id"], cur["family"])
        self.ledger.made(files, who)
        return files

    def _shown(self, state, text, refining=False, files=None, status="") -> dict:
        """Every output of a generating endpoint for the session's current font."""
        cur = session.current(state)
        res = cur["result"]
        out = {"state": state, "grid": html.grid(res, refining),
               "info": html.info(cur["name"], cur["source"], res, cur["family"]),
               "status": status, "map": session.map_value(state), "tester": html.tester(res, text),
               "a": gr.update(choices=self.fonts.choices(state)), "b": gr.update(choices=self.fonts.choices(state)),
               "history": html.history(session.kept(state), cur["name"])}
        if files is not None:
            out["download"] = gr.update(value=files[0], visible=True)
            out["files"] = files
        return out

    # ------------------------------------------------------------------ switching a glyph

    def candidates(self, char, state):
        """The pool of one glyph of the current font, for the candidate list."""
        res = session.current_result(state)
        if res is None or not char or char not in res.pool:
            return gr.update(choices=[], value=None)
        chosen = res.choice.get(char)
        choices = [(html.candidate_label(i, x, i == chosen, l1), i)
                   for i, (x, l1) in enumerate(zip(res.pool[char], candidate_l1s(res, char)))]
        return gr.update(choices=choices, value=chosen)

    def use_candidate(self, char, index, text, state, request: gr.Request = None):
        """Switch one glyph of the current font to another candidate; the downloads follow."""
        try:
            return self._switch(char, index, checks.limited(text, checks.MAX_TEXT, "the type tester text"), state,
                                private.owner(request))
        except Exception as e:  # noqa: BLE001
            msg = checks.message(e)
            gr.Warning(msg)
            return {"status": html.not_done(msg)}

    def _switch(self, char, index, text, state, who=None) -> dict:
        cur = session.current(state)
        i = checks.switchable(cur, char, index)
        res = cur["result"]
        self.studio.choose(res, char, i)
        files = self._written(state, who)
        x = res.pool[char][i]
        out = self._shown(state, text, files=files, status=f"**{char}** now uses candidate {i + 1}: {x.label()} "
                                                             f"(L1 {x.l1:.4f}, {x.commands} commands).")
        out["cand"] = self.candidates(char, state)
        return out

    # ------------------------------------------------------------------ the session's history

    def history_pick(self, text, state, evt: gr.EventData, request: gr.Request = None):
        """A click on a font of the history strip (its script sends ``{name}``): that font back on
        screen, its grid, tester, info and downloads as they were (its switched glyphs too)."""
        name = getattr(evt, "name", None)
        try:
            text = checks.limited(text, checks.MAX_TEXT, "the type tester text")
            state = session.restore(state, name)
        except KeyError:
            return {"status": html.not_done(f"this session keeps no font named {checks.quoted(name)} (it keeps the "
                                            f"last {session.MAX_KEPT})")}
        except Exception as e:  # noqa: BLE001
            return {"status": html.not_done(checks.message(e))}
        cur = session.current(state)
        files = self._written(state, private.owner(request))
        return self._shown(state, text, files=files, status=f"**{cur['name']}** is on screen again.")


class Views:
    """The cheap views: the λ slider's live preview and strip, the style sliders' preview. No
    refinement, nothing written: they run on their own lane beside the generations."""

    def __init__(self, studio, fonts: Fonts):
        self.studio, self.fonts = studio, fonts

    def interp_preview(self, a, b, t, word, state, licences=DEFAULTS.licences) -> str:
        """The λ slider's live view: the glyphs the font will have where the two fonts'
        outlines blend (``Studio.between``), the decoder's greedy raw ones elsewhere; no refinement."""
        try:
            t, word = checks.mix(t), checks.limited(word, checks.MAX_WORD, "the preview word")
            z = self.studio.interpolation(self.fonts.latent(a, state), self.fonts.latent(b, state), t, a, b).z
            chars = _word_chars(word, self.studio.chars)
            images, outlines = self.studio.preview(z, chars)
            advances = self.studio.advances(z, outlines, None)
            P.blended(self.studio.between(a, b, checks.licences(licences)), t, outlines, advances)
            sheet = P.preview_sheet(images, outlines, chars, columns=13 if len(chars) > 13 else len(chars))
            line = None
            if (word or "").strip():
                line = P.typeset(outlines, advances, word, em=40, max_width_em=24).svg
            return html.live_preview(t, sheet, line)
        except Exception as e:  # noqa: BLE001
            return html.problem(checks.message(e))

    def style_preview(self, base, word, weight, width, slant, contrast, x_height, serif, state) -> str:
        """The style sliders' live view: the moved code's synthesized images and their quick
        traces, the word set in them (empty: ``STYLE_TEXT``); no refinement."""
        try:
            word = checks.limited(word, checks.MAX_WORD, "the preview word")
            z0, amounts, short = _styled_code(self.studio, self.fonts, base, (weight, width, slant, contrast, x_height, serif), state)
            styled = self.studio.styler.styled(z0, amounts)
            text = "".join(c for c in word if c in self.studio.chars or c == " ").strip() or STYLE_TEXT
            chars = _word_chars(text, self.studio.chars)
            images, outlines = P.quick_glyphs(self.studio, styled.z, chars)
            advances = self.studio.advances(styled.z, outlines, None)
            sheet = P.preview_sheet(images, outlines, chars, columns=min(13, len(chars)))
            line = P.typeset(outlines, advances, text, em=56, max_width_em=20).svg
            return html.style_preview(short, amounts, styled.moved, sheet, line, styled.held)
        except Exception as e:  # noqa: BLE001
            return html.problem(checks.message(e))

    def interp_strip(self, a, b, word, state, licences=DEFAULTS.licences) -> str:
        """Seven steps from A to B, a word set in each."""
        try:
            word = checks.limited(word, checks.MAX_WORD, "the preview word")
            za, zb = self.fonts.latent(a, state), self.fonts.latent(b, state)
            drawn = self.studio.chars
            text = "".join(c for c in word if c in drawn or c == " ").strip() or STRIP_TEXT
            steps = P.interpolation_steps(self.studio, za, zb, STRIP_STEPS, _word_chars(text, drawn),
                                          self.studio.between(a, b, checks.licences(licences)))
            return html.strip(P.strip_svg(steps, text))
        except Exception as e:  # noqa: BLE001
            return html.problem(checks.message(e))


def _styled_code(studio, fonts: Fonts, base, values, state) -> tuple:
    """(the base's code, {slider: amount asked}, the base's short name)."""
    sd = studio.styles
    if sd is None:
        raise checks.Refused(f"the style sliders are unavailable: {studio.styles_problem}")
    amounts = checks.style_amounts(sd.names, values, STYLE_REACH)
    z0 = fonts.latent(base, state)
    short = base[len(GENERATED):] if base.startswith(GENERATED) else base
    return z0, amounts, short


def next_seed(seed) -> int:
    """The Random tab's "Another": the next seed."""
    try:
        return min(checks.seed(seed) + 1, checks.MAX_SEED)
    except checks.Refused:
        return 0


def typeset(text, state) -> str:
    """The type tester: ``text`` set in the session's current font."""
    try:
        text = checks.limited(text, checks.MAX_TEXT, "the type tester text")
    except checks.Refused as e:
        return html.problem(str(e))
    return html.tester(session.current_result(state), text)


# ---------------------------------------------------------------------------- the glyph inspector


def grid_pick(state, evt: gr.EventData):
    """A click on a glyph of the grid (its script sends ``trigger('click', {char})``): that
    glyph becomes the switcher's, which opens the inspector."""
    char = getattr(evt, "char", None)
    res = session.current_result(state)
    return gr.update(value=char) if res is not None and isinstance(char, str) and char in res.pool else gr.skip()

def candidate_l1s(res, char: str) -> list:
    """Every candidate of ``char``'s pool: its L1 at 64² to the synthesized image, one unit for
    all (the pool's own scores are at the stage each reached: 64² or 256²)."""
    cands = res.pool.get(char, [])
    drawn = render_outlines([c.outline or [] for c in cands], 64) if cands else []
    target = res.images64[res.chars.index(char)]
    return [float(np.abs(d - target).mean()) for d in drawn]


def inspect_glyph(char, state) -> str:
    """The glyph inspector of the current font's ``char`` (``html.inspector``)."""
    res = session.current_result(state)
    if res is None or not isinstance(char, str) or char not in res.pool:
        return html.NO_INSPECTOR
    return html.inspector(res, char, candidate_l1s(res, char))


def thumb_pick(char, state, evt: gr.EventData):
    """A click on a candidate's thumbnail in the inspector (``{index}``): it becomes the
    switcher's choice, for "Use this candidate"."""
    res = session.current_result(state)
    index = getattr(evt, "index", None)
    if res is None or not isinstance(char, str) or char not in res.pool or not isinstance(index, int) or \
            isinstance(index, bool) or not 0 <= index < len(res.pool[char]):
        return gr.skip()
    return gr.update(value=index)


class StyleMap:
    """The callbacks of the style map: selection, clicks, search, colouring, A and B."""

    def __init__(self, fonts: Fonts):
        self.fonts = fonts

    def select_font(self, name, state):
        if isinstance(name, str) and name in self.fonts.index:
            state = session.select(state, self.fonts.index[name])
        return state, session.map_value(state)

    def map_click(self, target, state, evt: gr.EventData):
        """A click on a point: the map's script sends ``trigger('click', {index, name})``, read
        as ``evt.index`` (a negative index is the session's font −1 − index)."""
        index = int(getattr(evt, "index", 0))
        name = self.fonts.point(index, state)
        if name is None:
            return {"status": "⚠️ that point is not on the map"}
        if index >= 0:
            state = session.select(state, index)
        out = {"state": state, "map": session.map_value(state), "status": f"Selected **{name}**."}
        if index >= 0:
            out["selected"] = name
        if target == TARGETS[1]:
            out["a"] = gr.update(value=name, choices=self.fonts.choices(state))
        elif target == TARGETS[2]:
            out["b"] = gr.update(value=name, choices=self.fonts.choices(state))
        return out

    def search(self, query, state):
        try:
            query = checks.limited(query, checks.MAX_QUERY, "the search")
        except checks.Refused as e:
            return state, session.map_value(state), gr.update(), html.not_done(str(e))
        if not query.strip() or self.fonts.map is None:
            state = session.highlight(state, [])
            return state, session.map_value(state), gr.update(), ""
        hits, best = self.fonts.search(query)
        state = session.highlight(state, hits[:200], best)
        if best is None:
            return state, session.map_value(state), gr.update(), f"No font on the map matches “{query}”."
        msg = f"{len(hits)} font(s) match “{query}”; selected **{self.fonts.names[best]}**."
        return state, session.map_value(state), self.fonts.names[best], msg

    def font_list(self, value, state, evt: gr.KeyUpData):
        """A font list's choices as the person types into it (its ``key_up``): the font it
        shows (``value``, first: the list marks its choice by position), then the session's
        fonts and the map's names that hold the typed text, found here (the list itself holds
        a few dozen; Gradio's own filter sees only those). Keys that move within the list, and
        a text over the length limit, leave it as it is."""
        if evt.key in NAVIGATION_KEYS:
            return gr.skip()
        try:
            found = self.fonts.choices(state, evt.input_value)
        except checks.Refused:
            return gr.skip()
        shown = [value] if isinstance(value, str) and value else []
        return gr.update(choices=shown + [n for n in found if n not in shown])

    def find_fonts(self, query: str) -> list[str]:
        """The map's fonts whose name contains ``query`` (any case): the exact name, then
        names that begin with it, then the others; at most 50 (the font lists' own search)."""
        return self.fonts.find(query)

    @staticmethod
    def colour(field, state):
        state = session.colour(state, field)
        return state, session.map_value(state)

    def use_as(self, which, name, state):
        if not name:
            return gr.update(), "Choose a font first."
        if name not in self.fonts.index:
            return gr.update(), html.not_done(f"no font named {checks.quoted(name)} on the style map")
        return gr.update(value=name, choices=self.fonts.choices(state)), f"Interpolation {which} = **{name}**."

