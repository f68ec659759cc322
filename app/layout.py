"""The studio's page: the ``gr.Blocks`` tree and the wiring of its events to the callbacks
of ``app.handlers``. Results live in the session's ``gr.State`` (``app.session``).

Named endpoints (``api_name``), usable from ``gradio_client``:
  fewshot_svg(files, chars, refine, seed, samples, text, regenerate, scale, shift, family, licences)
                                                               references from SVG glyph files
  svg_placement(files, chars, scale, shift)                    how those files are placed (a preview)
  fewshot_font(file, chars, refine, seed, samples, text, regenerate, family, licences)
                                                               references from a TTF/OTF/Type 1 file
  fewshot_example(example, chars, refine, seed, samples, text, regenerate, family, licences)
                                                               a test-split example font
  reconstruct(font, refine, seed, samples, text, family, licences)   a style-map font from its own code
  interpolate(a, b, t, refine, seed, samples, text, family, licences)  the font at λ
  random_font(seed, temperature, refine, samples, text, family, licences)  a font from the latent prior
  interp_preview(a, b, t, word, licences)                      the slider's live view (cheap): the
                                                               fonts' outlines blended where they can be
  interp_strip(a, b, word, licences)                           7 steps from A to B
  styled(base, weight, width, slant, contrast, x_height, serif, refine, seed, samples, text, family, licences)
                                                               a font with the named style sliders moved
  style_preview(base, word, weight, width, slant, contrast, x_height, serif)   their live view (cheap)
  typeset(text)                                                the type tester
  candidates(char)                                             one glyph's candidate pool (a list)
  use_candidate(char, index, text)                             switch that glyph; downloads follow
  select_font(name), search(query), colour(field)              the style map
  find_fonts(query)                                            the map's fonts whose names hold it (≤ 50)
Generating endpoints return (grid html, info, status, zip, files, map, tester html, A, B)
(``text`` is the type tester's; ``family`` the "Font name" field, empty: the command line's
default name; ``licences`` "ofl" or "any", the licence switch, as ``--family`` and
``--licences``); a refused input leaves every result as it was and says why in the status.
A session's fonts are named "★ <name>" as A or B of an interpolation; a font name is looked up on the map and among the session's fonts, never opened as a path.
The font lists hold a few dozen names, filled from the server as the person types: the
page's config and API schema never list the map's thousands (the page stays light).
Every free-text input has a length limit (``app.checks``), checked by the handler as well
as by the page. A session idle for the session TTL ends (``app.expiry``).
"""
from __future__ import annotations

import functools
import inspect

import gradio as gr

from model.outline.charset import LETTERS
from model.outline.svg.placement import SCALE_RANGE, SHIFT_RANGE_EM
from model.report.preview import sample_text
from model.synthesis.settings import DEFAULTS, LIMITS

from . import compress, html, inputs, private, session
from . import map as stylemap
from .checks import MAX_FAMILY_TEXT, MAX_LETTERS, MAX_QUERY, MAX_SAMPLES, MAX_SEED, MAX_TEXT, MAX_WORD
from .css import CSS, THEME
from .downloads import Downloads
from .expiry import DEFAULT_TTL_S, Expiry
from .fonts import FONT_TYPES, Fonts
from .handlers import (STYLE_REACH, STYLE_TEXT, TARGETS, Generate, StyleMap, Views, grid_pick, inspect_glyph, next_seed,
                       thumb_pick, typeset)

MAX_REFERENCES, RANDOM_TEMPERATURE = LIMITS.max_references, DEFAULTS.random_temperature

DEFAULT_REFERENCES = list("ABab")
SEARCH_HINT = "type a part of its name to search the map and your fonts"
# the licence switch: what it says → Settings.licences (docs/licences.md)
LICENCE_CHOICES = [("only from fonts I may ship under the OFL (default)", "ofl"), ("from fonts of any licence", "any")]
# the style sliders, in model.data.style_directions.SLIDERS' order, and what their ends do
STYLE_SLIDERS = {"weight": "− lighter, + bolder", "width": "− narrower, + wider", "slant": "+ leans right",
                 "contrast": "+ thinner hairlines", "x-height": "+ taller lowercase", "serif": "+ serifs"}
# a click on a glyph of the grid picks it (the switcher and the inspector follow): one listener
# on the component, which outlives the grid's redraws
GRID_CLICKS = """element.addEventListener('click', (e) => {
  const cell = e.target.closest('.dvf-cell');
  if (cell && cell.dataset.char) trigger('click', {char: cell.dataset.char});
});"""
# what a generating endpoint returns, in order
OUTPUTS = ("state", "grid", "info", "status", "download", "files", "map", "tester", "a", "b", "history")
THUMB_CLICKS = """element.addEventListener('click', (e) => {
  const fig = e.target.closest('.dvf-thumb');
  if (!fig || fig.dataset.index == null) return;
  element.querySelectorAll('.dvf-thumb.dvf-picked').forEach((f) => f.classList.remove('dvf-picked'));
  fig.classList.add('dvf-picked');
  trigger('click', {index: Number(fig.dataset.index)});
});"""
HISTORY_CLICKS = """element.addEventListener('click', (e) => {
  const fig = e.target.closest('.dvf-kept');
  if (fig && fig.dataset.name) trigger('click', {name: fig.dataset.name});
});"""


def build(studio, work_dir: str | None = None, session_ttl: float = DEFAULT_TTL_S) -> tuple[gr.Blocks, dict]:
    """The Blocks and what ``launch`` needs besides (css, the session sweeper's lifespan,
    gzip for the page and its JSON; head-free: scripts ride on the map). Gradio's copies of
    the files go after a TTL too."""
    fonts, downloads = Fonts(studio), Downloads(work_dir, session_ttl)
    expiry, ledger = Expiry(session_ttl, downloads), private.Ledger(downloads.work, session_ttl)
    c = {}
    ttl = max(1, int(session_ttl))
    with gr.Blocks(title="DeepVecFont studio", delete_cache=(max(1, min(1800, ttl // 2)), ttl)) as demo:
        # one dict per session, made by session.initial; ended by app.expiry once idle for the TTL
        # (not time_to_live, which counts from the last write and leaves Gradio's copy of the page)
        c["state"] = gr.State(session.initial, delete_callback=expiry.ended)
        gr.HTML(html.title(studio.chars))
        _map_panel(c, fonts, list(getattr(studio, "warnings", [])))
        with gr.Tabs():
            _fewshot_tab(c, fonts, studio.chars)
            _interpolation_tab(c, fonts)
            _style_tab(c, fonts)
            _random_tab(c)
        _current_font(c, studio.chars)
        gen, views = Generate(studio, fonts, downloads, ledger), Views(studio, fonts)
        _wire_generation(c, gen)
        _wire_views(c, gen, views)
        _wire_map(c, StyleMap(fonts), fonts.map is not None)
        preview_in = [c["a"], c["b"], c["t"], c["word"], c["state"], c["licences"]]
        demo.load(views.interp_preview, preview_in, c["live"], api_name=False)
        demo.load(views.interp_strip, [c["a"], c["b"], c["word"], c["state"], c["licences"]], c["strip"], api_name=False)
    demo.queue(default_concurrency_limit=1, max_size=64)
    demo.dvf = {"downloads": downloads, "expiry": expiry, "ledger": ledger}  # for the tests to look into
    return demo, {"css": CSS, "allowed_paths": [stylemap.PLOTLY_JS, downloads.work], "theme": THEME,
                  # gzip outermost: the owner checks read the replies uncompressed
                  "app_kwargs": {"lifespan": expiry.lifespan,
                                 "middleware": compress.middleware() + [private.middleware(ledger)]}}


# ---------------------------------------------------------------------------- the tree


def _map_panel(c: dict, fonts: Fonts, warnings: list):
    with gr.Row(equal_height=False):
        with gr.Column(scale=3, min_width=480):
            c["map"] = stylemap.style_map_component(fonts.map, fonts.word, fonts.categories) \
                if fonts.map is not None else gr.HTML(html.NO_MAP)
        with gr.Column(scale=2, min_width=340):
            c["search"] = gr.Textbox(label="Find a font on the map (Enter)", placeholder="e.g. Serif Bold",
                                     elem_id="search", max_length=MAX_QUERY)
            # custom values reach the handlers, which refuse any name not on the map (a short
            # message, where Gradio's own check would list all the map's names); the list holds
            # what the server finds for the text typed (``_wire_font_lists``), not the whole map
            c["selected"] = inputs.Dropdown([], value=None, label="Selected font (click the map, or pick it here)",
                                            info=SEARCH_HINT, elem_id="selected-font", allow_custom_value=True)
            with gr.Row():
                c["recon"] = gr.Button("Generate this font", variant="secondary", elem_id="recon-btn", scale=2,
                                       min_width=140)
                c["as_a"] = gr.Button("Use as A", scale=1, min_width=80)
                c["as_b"] = gr.Button("Use as B", scale=1, min_width=80)
            c["target"] = inputs.Radio(TARGETS, value=TARGETS[0], label="A click on the map sets",
                                       elem_id="click-target")
            c["colour"] = inputs.Radio(list(stylemap.COLOUR_FIELDS), value=session.DEFAULT_COLOUR,
                                       label="Colour the map by", elem_id="colour-by")
            c["status"] = gr.Markdown(html.startup_status(warnings), elem_id="status", elem_classes=["dvf-status"])
            c["family"] = gr.Textbox(label="Font name of the fonts you make (empty: named after their source)",
                                     placeholder="e.g. My Sans (letters, digits and spaces, at most 31)",
                                     elem_id="family", max_length=MAX_FAMILY_TEXT)
            c["licences"] = inputs.Radio(LICENCE_CHOICES, value=DEFAULTS.licences, label="Borrow glyphs",
                                         elem_id="licences")
            with gr.Accordion("Generation settings", open=False):
                c["refine"] = gr.Checkbox(True, label="Refine the vector glyphs (slower, cleaner)", elem_id="refine")
                c["samples"] = inputs.Slider(1, MAX_SAMPLES, value=20, step=1, label="Candidates per glyph (N_s)")
                c["seed"] = inputs.Number(0, minimum=0, maximum=MAX_SEED, step=1, label="Sampling seed")
                c["regen"] = gr.Checkbox(False, label="Few-shot: regenerate my reference glyphs too (by default "
                                                      "they come back as given)", elem_id="regen-refs")


def _fewshot_tab(c: dict, fonts: Fonts, chars: str):
    """``chars``: the checkpoint's set, every one of them a reference the model takes."""
    refs_label = f"Reference {'letters' if chars == LETTERS else 'characters'} (1 to {MAX_REFERENCES})"
    with gr.Tab("Few-shot", id="fewshot"), gr.Tabs():
        with gr.Tab("SVG glyphs"):
            with gr.Row():
                c["svg_files"] = gr.File(file_count="multiple", file_types=[".svg"], type="filepath",
                                         label=f"1 to {MAX_REFERENCES} SVG files, one glyph each (A_.svg, a.svg, "
                                               "uni0041.svg, glyph-b.svg …)", elem_id="svg-files", scale=3)
                with gr.Column(scale=2):
                    c["svg_chars"] = gr.Textbox(label="Which letter each file is (optional)",
                                                placeholder="one per file in upload order, ? = from its name",
                                                elem_id="svg-chars", max_length=MAX_LETTERS)
                    c["svg_go"] = gr.Button("Generate from the SVG glyphs", variant="primary", elem_id="svg-go")
            _placement_panel(c)
        with gr.Tab("Font file"):
            with gr.Row():
                c["font_file"] = gr.File(file_types=FONT_TYPES, type="filepath",
                                         label="A TTF, OTF, TTC or Type 1 font", scale=2, elem_id="font-file")
                c["font_go"] = gr.Button("Generate from the ticked letters", variant="primary", scale=1,
                                         elem_id="font-go")
            c["font_chars"] = inputs.CheckboxGroup(list(chars), value=DEFAULT_REFERENCES, label=refs_label,
                                               elem_id="font-chars")
        with gr.Tab("Example font"):
            names = list(fonts.examples)
            with gr.Row():
                c["example"] = inputs.Dropdown(names, value=names[0] if names else None, allow_custom_value=False,
                                               label="Test-split fonts the model has not seen", scale=2,
                                               elem_id="example-font")
                c["example_go"] = gr.Button("Generate from the ticked letters", variant="primary", scale=1)
            c["example_chars"] = inputs.CheckboxGroup(list(chars), value=DEFAULT_REFERENCES, label=refs_label)


def _placement_panel(c: dict):
    """The SVG references as the model will read them, and the person's correction of the
    placement that a generation then uses."""
    with gr.Accordion("Placement: check the uploaded glyphs on the baseline and correct them", open=True):
        c["svg_preview"] = gr.HTML(html.NO_PLACEMENT, elem_id="svg-placement")
        with gr.Row():
            c["svg_scale"] = inputs.Slider(SCALE_RANGE[0], SCALE_RANGE[1], value=1.0, step=0.01,
                                           label="Scale (× the size read from the files)", elem_id="svg-scale")
            c["svg_shift"] = inputs.Slider(SHIFT_RANGE_EM[0], SHIFT_RANGE_EM[1], value=0.0, step=0.005,
                                           label="Move up (em; negative: down)", elem_id="svg-shift")


def _interpolation_tab(c: dict, fonts: Fonts):
    a0, b0 = fonts.ends()
    with gr.Tab("Interpolation", id="interp"):
        with gr.Row():
            c["a"] = inputs.Dropdown([a0] if a0 else [], value=a0, label="Font A", info=SEARCH_HINT,
                                     allow_custom_value=True, elem_id="font-a")
            c["b"] = inputs.Dropdown([b0] if b0 else [], value=b0, label="Font B", info=SEARCH_HINT,
                                     allow_custom_value=True, elem_id="font-b")
            c["word"] = gr.Textbox("", label="Preview a word (empty: all 52 letters)", placeholder="e.g. Hamburg",
                                   elem_id="word", max_length=MAX_WORD)
        with gr.Row():
            c["t"] = inputs.Slider(0, 1, value=0.5, step=0.01, label="λ (A → B): drag for a live preview; release "
                                   "for the refined font", elem_id="lambda", scale=4)
            c["interp_go"] = gr.Button("Refine at λ", variant="primary", scale=1, elem_id="interp-go")
        c["live"] = gr.HTML(html.NO_INTERPOLATION, elem_id="live-preview")
        c["strip"] = gr.HTML("", elem_id="strip")


def _style_tab(c: dict, fonts: Fonts):
    """The named style sliders (``model.data.style_directions``) on any font: a map font, one of the
    session's (an interpolation, a random draw, a few-shot result)."""
    a0, _ = fonts.ends()
    with gr.Tab("Style sliders", id="style"):
        with gr.Row():
            c["style_base"] = inputs.Dropdown([a0] if a0 else [], value=a0, label="Font to restyle", info=SEARCH_HINT,
                                              allow_custom_value=True, elem_id="style-base")
            c["style_word"] = gr.Textbox("", label=f"Preview a word (empty: {STYLE_TEXT})", elem_id="style-word",
                                         max_length=MAX_WORD)
        with gr.Row():
            for name, hint in STYLE_SLIDERS.items():
                c[f"style_{name}"] = inputs.Slider(-STYLE_REACH, STYLE_REACH, value=0.0, step=0.1,
                                                   label=f"{name.capitalize()} ({hint})",
                                                   elem_id=f"style-{name}", min_width=150)
        with gr.Row():
            c["style_reset"] = gr.Button("Reset the sliders", scale=1, elem_id="style-reset")
            c["style_go"] = gr.Button("Generate this style", variant="primary", scale=2, elem_id="style-go")
        c["style_live"] = gr.HTML(html.NO_STYLE, elem_id="style-preview")


def _random_tab(c: dict):
    with gr.Tab("Random", id="random"), gr.Row():
        c["r_seed"] = inputs.Number(1, minimum=0, maximum=MAX_SEED, step=1, label="Seed", elem_id="random-seed")
        c["r_temp"] = inputs.Slider(0.1, 2.0, value=RANDOM_TEMPERATURE, step=0.05,
                                    label="Temperature (latent scale; 1 = N(0, I))")
        c["r_go"] = gr.Button("Generate", variant="primary", elem_id="random-go")
        c["r_next"] = gr.Button("Another", elem_id="another")


def _current_font(c: dict, chars: str):
    """``chars``: the checkpoint's set, the glyphs of every font it makes."""
    gr.HTML(html.SECTION_CURRENT)
    c["info"] = gr.Markdown("", elem_id="font-info")
    with gr.Row(equal_height=False):
        with gr.Column(scale=3):
            c["text"] = gr.Textbox(sample_text(chars), lines=4, label="Type tester", elem_id="tester-text",
                                   max_length=MAX_TEXT)
            c["tester"] = gr.HTML(html.NO_TESTER, elem_id="tester")
        with gr.Column(scale=1, min_width=260):
            c["download"] = gr.DownloadButton(f"Download zip ({len(chars)} SVGs, OTF, TTF, WOFF2, UFO, contact sheet)",
                                              visible=False, variant="primary", elem_id="download")
            c["files"] = gr.File(label="Files", file_count="multiple", interactive=False, elem_id="files")
    with gr.Row(equal_height=True):
        what = "letter" if chars == LETTERS else "character"
        c["char"] = inputs.Dropdown(list(chars), value=None, label=f"Switch a glyph: {what}", scale=1,
                                    min_width=120, elem_id="pick-char")
        c["cand"] = inputs.Dropdown([], value=None, label="its candidates (source, L1 to the synthesized image, "
                                    "commands)", scale=4, elem_id="pick-cand")
        c["use"] = gr.Button("Use this candidate", scale=1, min_width=140, elem_id="pick-use")
    c["inspector"] = gr.HTML(html.NO_INSPECTOR, elem_id="inspector", js_on_load=THUMB_CLICKS)
    c["history"] = gr.HTML(html.NO_HISTORY, elem_id="history", js_on_load=HISTORY_CLICKS)
    c["grid"] = gr.HTML(html.NO_FONT, elem_id="glyph-grid", js_on_load=GRID_CLICKS)


# ---------------------------------------------------------------------------- the wiring


def _named(fn, c: dict):
    """``fn`` as Gradio calls it: its dicts, keyed by output name, keyed by component
    instead. ``functools.wraps`` keeps the signature Gradio reads (``gr.Progress``,
    ``gr.EventData``)."""
    if inspect.isgeneratorfunction(fn):
        @functools.wraps(fn)
        def each(*args, **kwargs):
            for out in fn(*args, **kwargs):
                yield {c[k]: v for k, v in out.items()}
        return each

    @functools.wraps(fn)
    def once(*args, **kwargs):
        return {c[k]: v for k, v in fn(*args, **kwargs).items()}
    return once


def _wire_generation(c: dict, gen: Generate):
    outs = [c[k] for k in OUTPUTS]
    # the endpoints' own inputs, then the font's name and licence switch (last: added after the
    # others, so that calls that leave them out keep their order), then the session
    naming = [c["family"], c["licences"], c["state"]]
    settings = [c["refine"], c["seed"], c["samples"], c["text"]] + naming
    # the progress shows on the font being made, not over the map and the font fields
    heavy = dict(outputs=outs, concurrency_id="generate", concurrency_limit=1,
                 show_progress_on=[c["grid"], c["info"]])

    def admitted(listener):
        """A click, answered at once with the session's place in the line (``app.lane``: one
        font at a time per session), then the generation if it was let in."""
        return listener(gen.admit, c["state"], c["status"], api_name=False, concurrency_id="admit",
                        concurrency_limit=None, show_progress="hidden")  # queued: its refusal is a toast

    few = settings[:4] + [c["regen"]] + naming  # few-shot also asks whether to keep the references
    placed = [c["svg_scale"], c["svg_shift"]]  # the placement the person confirmed in the preview
    admitted(c["svg_go"].click).success(_named(gen.fewshot_svg, c), [c["svg_files"], c["svg_chars"]] + few[:5] + placed
                                        + naming, api_name="fewshot_svg", **heavy)
    admitted(c["font_go"].click).success(_named(gen.fewshot_font, c), [c["font_file"], c["font_chars"]] + few,
                                         api_name="fewshot_font", **heavy)
    admitted(c["example_go"].click).success(_named(gen.fewshot_example, c), [c["example"], c["example_chars"]] + few,
                                            api_name="fewshot_example", **heavy)
    admitted(c["recon"].click).success(_named(gen.reconstruct, c), [c["selected"]] + settings, api_name="reconstruct",
                                       **heavy)
    interp_in = [c["a"], c["b"], c["t"]] + settings
    admitted(c["interp_go"].click).success(_named(gen.interpolate, c), interp_in, api_name="interpolate", **heavy)
    # a release refines at the last λ let go of (always_last: one waits behind the running one)
    c["t"].release(_named(gen.interpolate, c), interp_in, api_name=False, trigger_mode="always_last", **heavy)
    style_in = [c["style_base"]] + _style_values(c) + settings
    admitted(c["style_go"].click).success(_named(gen.styled, c), style_in, api_name="styled", **heavy)
    random_in = [c["r_seed"], c["r_temp"], c["refine"], c["samples"], c["text"]] + naming
    admitted(c["r_go"].click).success(_named(gen.random_font, c), random_in, api_name="random_font", **heavy)
    admitted(c["r_next"].click(next_seed, c["r_seed"], c["r_seed"], api_name=False, queue=False).then).success(
        _named(gen.random_font, c), random_in, api_name=False, **heavy)
    c["history"].click(_named(gen.history_pick, c), [c["text"], c["state"]], outs, api_name=False,
                       concurrency_id="history", concurrency_limit=1, show_progress="hidden")


def _style_values(c: dict) -> list:
    return [c[f"style_{name}"] for name in STYLE_SLIDERS]


def _wire_views(c: dict, gen: Generate, views: Views):
    live = dict(outputs=c["live"], concurrency_id="preview", concurrency_limit=1, show_progress="hidden",
                trigger_mode="always_last")
    preview_in = [c["a"], c["b"], c["t"], c["word"], c["state"], c["licences"]]
    strip_in = [c["a"], c["b"], c["word"], c["state"], c["licences"]]
    c["t"].change(views.interp_preview, preview_in, api_name="interp_preview", **live)
    for comp in (c["a"], c["b"], c["word"], c["licences"]):
        comp.change(views.interp_preview, preview_in, api_name=False, **live)
        comp.change(views.interp_strip, strip_in, c["strip"], api_name="interp_strip" if comp is c["a"] else False,
                    concurrency_id="preview", concurrency_limit=1, trigger_mode="always_last")
    style_in = [c["style_base"], c["style_word"]] + _style_values(c) + [c["state"]]
    for comp in [c["style_base"], c["style_word"]] + _style_values(c):
        comp.change(views.style_preview, style_in, c["style_live"], api_name="style_preview" if comp is c["style_base"]
                    else False, concurrency_id="preview", concurrency_limit=1, trigger_mode="always_last",
                    show_progress="hidden")
    c["style_reset"].click(lambda: [0.0] * len(STYLE_SLIDERS), None, _style_values(c), api_name=False, queue=False)
    placement_in = [c["svg_files"], c["svg_chars"], c["svg_scale"], c["svg_shift"]]
    for comp in (c["svg_files"], c["svg_chars"], c["svg_scale"], c["svg_shift"]):
        comp.change(gen.svg_placement, placement_in, c["svg_preview"], concurrency_id="preview", concurrency_limit=1,
                    trigger_mode="always_last", show_progress="hidden",
                    api_name="svg_placement" if comp is c["svg_files"] else False)
    c["char"].change(gen.candidates, [c["char"], c["state"]], c["cand"], api_name="candidates")
    c["grid"].click(grid_pick, c["state"], c["char"], api_name=False, queue=False, show_progress="hidden")
    c["inspector"].click(thumb_pick, [c["char"], c["state"]], c["cand"], api_name=False, queue=False,
                         show_progress="hidden")
    c["char"].change(inspect_glyph, [c["char"], c["state"]], c["inspector"], api_name="inspect",
                     concurrency_id="preview", concurrency_limit=1, show_progress="hidden")
    c["use"].click(_named(gen.use_candidate, c), [c["char"], c["cand"], c["text"], c["state"]],
                   [c[k] for k in OUTPUTS] + [c["cand"]], api_name="use_candidate", concurrency_id="generate",
                   concurrency_limit=1).then(inspect_glyph, [c["char"], c["state"]], c["inspector"], api_name=False,
                                             show_progress="hidden")
    c["text"].change(typeset, [c["text"], c["state"]], c["tester"], api_name="typeset",
                     trigger_mode="always_last", show_progress="hidden")


def _wire_map(c: dict, smap: StyleMap, clickable: bool):
    c["selected"].input(smap.select_font, [c["selected"], c["state"]], [c["state"], c["map"]],
                        api_name="select_font")
    c["search"].submit(smap.search, [c["search"], c["state"]], [c["state"], c["map"], c["selected"], c["status"]],
                       api_name="search")
    c["colour"].change(smap.colour, [c["colour"], c["state"]], [c["state"], c["map"]], api_name="colour")
    if clickable:
        c["map"].click(_named(smap.map_click, c), [c["target"], c["state"]],
                       [c["state"], c["map"], c["selected"], c["status"], c["a"], c["b"]], api_name=False)
    c["as_a"].click(lambda n, s: smap.use_as("A", n, s), [c["selected"], c["state"]], [c["a"], c["status"]],
                    api_name=False)
    c["as_b"].click(lambda n, s: smap.use_as("B", n, s), [c["selected"], c["state"]], [c["b"], c["status"]],
                    api_name=False)
    _wire_font_lists(c, smap)


def _wire_font_lists(c: dict, smap: StyleMap):
    """The font lists (selected, A, B) fill as the person types: each key asks the server
    for the names that hold the text. ``find_fonts`` is the same search for API clients."""
    for key in ("selected", "a", "b", "style_base"):
        c[key].key_up(smap.font_list, [c[key], c["state"]], c[key], api_name=False, queue=False,
                      show_progress="hidden")
    gr.api(smap.find_fonts, api_name="find_fonts", queue=False)
