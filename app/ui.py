"""The studio's page: layout and callbacks. Every callback turns the page's inputs into a
call of ``model.synthesis.studio.Studio`` or ``model.preview`` and formats what comes back; results
live in the session's ``gr.State``, never in this module.

Named endpoints (``api_name``), usable from ``gradio_client``:
  fewshot_svg(files, chars, refine, seed, samples, text)       references from SVG glyph files
  fewshot_font(file, chars, refine, seed, samples, text)       references from a TTF/OTF/Type 1 file
  fewshot_example(example, chars, refine, seed, samples, text) a test-split example font
  reconstruct(font, refine, seed, samples, text)               a style-map font from its own code
  interpolate(a, b, t, refine, seed, samples, text)            the font at λ
  random_font(seed, temperature, refine, samples, text)        a font from the latent prior
  interp_preview(a, b, t, word)                                the slider's live view (cheap)
  interp_strip(a, b, word)                                     7 steps from A to B
  typeset(text)                                                the type tester
  candidates(char)                                             one glyph's candidate pool (a list)
  use_candidate(char, index, text)                             switch that glyph; downloads follow
  select_font(name), search(query), colour(field)              the style map
Generating endpoints return (grid html, info, status, zip, files, map, tester html, A, B)
(``text`` is the type tester's); a refused input leaves every result as it was and says
why in the status. A session's fonts are named "★ <name>" as A or B of an interpolation.
"""
from __future__ import annotations

import glob
import html
import json
import os
import re
import shutil
import tempfile
import time
import zipfile

import gradio as gr
import numpy as np

from model import EXAMPLES_DIR, ROOT
from model.report import preview as P
from model.synthesis.studio import RANDOM_TEMPERATURE
from model.outline.glyph import CHARS, GlyphError

from . import map as stylemap

MAX_UPLOAD_BYTES = 5 * 1024 * 1024
MAX_REFERENCES = 8
FONT_TYPES = [".ttf", ".otf", ".ttc", ".otc", ".pfb", ".pfa", ".t1"]
GENERATED = "★ "  # prefix that tells a session's generated fonts from the map's in the A/B lists
DEFAULT_TEXT = "Hamburgefonstiv\nThe quick brown fox jumps over the lazy dog"
TARGETS = ["selection only", "interpolation A", "interpolation B"]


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


class Refused(Exception):
    """An input the page turns down with a message; results on screen stay."""


def _check_size(path: str, what: str = "file"):
    size = os.path.getsize(path)
    if size > MAX_UPLOAD_BYTES:
        raise Refused(f"{os.path.basename(path)} is {size / 2**20:.1f} MB; a {what} may be at most 5 MB.")


def _message(e: Exception) -> str:
    if isinstance(e, (GlyphError, Refused, FileNotFoundError)):
        return str(e)
    return f"{type(e).__name__}: {e}"


def _initial_state() -> dict:
    return {"current": None, "generated": [], "selected": None, "highlight": [], "colour": "serif / sans / script",
            "counter": 0}


class StudioApp:
    """The page around one loaded ``Studio`` (read-only, shared by all sessions)."""

    def __init__(self, studio, work_dir: str | None = None):
        self.studio = studio
        self.sm = studio.style_map
        self.work = work_dir or tempfile.mkdtemp(prefix="dvf-app-")
        self.examples = example_fonts()
        # the map's names, made unique (a family may ship the same full name twice)
        self.names, self.index = [], {}
        for i, n in enumerate(self.sm.names() if self.sm is not None else []):
            shown = n if n not in self.index else f"{n} ({i})"
            self.names.append(shown)
            self.index[shown] = i

    # ------------------------------------------------------------------ formatting

    def map_value(self, state) -> str:
        gen = [{"name": g["name"], "x": g["x"], "y": g["y"], "nearest": g["nearest"]} for g in state["generated"]]
        return stylemap.value(state["colour"], state["selected"], state["highlight"], gen)

    def font_choices(self, state) -> list:
        return [GENERATED + g["name"] for g in reversed(state["generated"])] + self.names

    def grid(self, res, refining: bool = False) -> str:
        refs = set(res.references)
        images = res.images256 if res.images256 is not None else res.images64
        cells = []
        for i, c in enumerate(CHARS):
            is_ref = c in refs
            refined = ('<div class="dvf-wait">refining…</div>' if refining
                       else P.glyph_svg(res.final.get(c) or [], 72))
            src = ""
            if not refining and c in res.choice:
                x = res.pool[c][res.choice[c]]
                src = (f'<em class="dvf-src dvf-src-{x.source}" title="{html.escape(x.detail)}">'
                       f'{html.escape(x.source)}</em>')
            cells.append(
                f'<div class="dvf-cell{" dvf-ref" if is_ref else ""}" data-char="{c}" data-source="'
                f'{res.pool[c][res.choice[c]].source if c in res.choice and not refining else ""}">'
                f'<div class="dvf-cell-head"><b>{c}</b>{"<span>reference</span>" if is_ref else ""}{src}</div>'
                f'<div class="dvf-panels"><img alt="synthesized {c}" src="{P.data_uri(P.image_png(images[i], 96))}"/>'
                f'{P.command_svg(res.raw.get(c) or [], 72)}{refined}</div></div>')
        return ('<div class="dvf-grid-legend">each letter: <b>synthesized image</b> · <b>raw vector glyph</b>, one '
                'colour per drawing command · <b>refined glyph</b> and where it came from (model sample, nearest '
                'training font, traced image)' + (' (refining…)' if refining else '')
                + '</div><div class="dvf-grid">' + "".join(cells) + "</div>")

    def info(self, cur) -> str:
        res = cur["result"]
        near = ", ".join(f"**{n}** ({d:.2f})" for n, d in res.nearest) or "—"
        refs = " ".join(res.references) if res.references else "none (its own code)"
        secs = res.seconds
        timing = f"{secs.get('total', 0):.1f} s" + (f" (refinement {secs['refine']:.1f} s)" if secs.get("refine") else "")
        lines = [f"### {cur['name']}", f"{cur['source']} · references: {refs} · {timing}",
                 f"**3 nearest training fonts:** {near}"]
        if res.notes:
            lines.append("<small>" + " · ".join(res.notes[:6]) + "</small>")
        return "\n\n".join(lines)

    def tester(self, state, text: str) -> str:
        cur = state.get("current")
        if cur is None:
            return '<div class="dvf-empty">Generate a font to see your text set in it.</div>'
        res = cur["result"]
        ts = P.typeset(res.final, res.advances, text or "", em=44, max_width_em=24)
        note = (f'<div class="dvf-note">not in the font (shown as boxes): {" ".join(ts.missing)}</div>'
                if ts.missing else "")
        return f'<div class="dvf-tester">{ts.svg}</div>{note}'

    # ------------------------------------------------------------------ generation

    def _latent(self, name: str, state) -> np.ndarray:
        if not name:
            raise Refused("choose a font (click the map or use the list)")
        if name.startswith(GENERATED):
            for g in state["generated"]:
                if g["name"] == name[len(GENERATED):]:
                    return np.asarray(g["z"], np.float32)
            raise Refused(f"'{name[len(GENERATED):]}' is not one of this session's fonts")
        if name in self.index:
            return self.sm.latents[self.index[name]]
        return self.studio.latent_of(name)

    def _outputs(self, state, text, refining=False, files=None, status=""):
        cur = state["current"]
        res = cur["result"]
        out = {self.c["state"]: state, self.c["grid"]: self.grid(res, refining), self.c["info"]: self.info(cur),
               self.c["status"]: status, self.c["map"]: self.map_value(state),
               self.c["tester"]: self.tester(state, text),
               self.c["a"]: gr.update(choices=self.font_choices(state)),
               self.c["b"]: gr.update(choices=self.font_choices(state))}
        if files is not None:
            out[self.c["download"]] = gr.update(value=files[0], visible=True)
            out[self.c["files"]] = files
        return out

    def _generate(self, state, z, refs, name, source, extra, refine, seed, samples, text, progress):
        """Raw glyphs first (shown at once), then refinement with progress, then the download."""
        studio = self.studio
        seed, samples = int(seed), int(samples)
        if not 1 <= samples <= 64:
            raise Refused(f"candidates per glyph must be within 1 and 64, not {samples}")
        state = dict(state)
        state["counter"] += 1
        name = f"{name} #{state['counter']}"
        t0 = time.perf_counter()
        progress(0.05, desc="drawing glyphs")
        res = studio.generate(z, refs, samples=samples, refine=False, seed=seed)
        xy = [round(float(v), 3) for v in self.sm.place(z)] if self.sm is not None else [0.0, 0.0]
        entry = {"name": name, "z": [float(v) for v in z], "x": xy[0], "y": xy[1],
                 "nearest": [n for n, _ in res.nearest]}
        state["generated"] = [g for g in state["generated"] if g["name"] != name] + [entry]
        state["current"] = {"name": name, "source": source, "result": res, "extra": extra}
        if refine:
            out = self._outputs(state, text, refining=True,
                                status=f"Raw glyphs of **{name}** shown; refining the vectors…")
            out[self.c["download"]] = gr.update(visible=False)  # the zip on show is the previous font's
            yield out

            def tick(f):
                progress(f, desc="refining glyphs")

            studio.refine(res, progress=tick)  # the raw result on screen, finished in place
            state["current"] = {"name": name, "source": source, "result": res, "extra": extra}
        progress(0.98, desc="writing the font and the zip")
        files = self._files(res, name, extra)
        done = "refined" if refine else "raw, unrefined"
        yield self._outputs(state, text, files=files,
                            status=f"Generated **{name}** ({done}) in {time.perf_counter() - t0:.1f} s.")

    def _files(self, res, name, extra) -> list:
        """The downloads of a result: the zip, and the font and contact sheet on their own."""
        self._prune()
        folder = tempfile.mkdtemp(dir=self.work)
        base = re.sub(r"[^A-Za-z0-9]+", "-", name).strip("-") or "font"
        zip_path = os.path.join(folder, f"{base}.zip")
        family = re.sub(r"\s*#\d+$", "", name)
        P.bundle(self.studio, res, zip_path, family, extra)
        # the font and the sheet also on their own, for a look without unzipping
        with zipfile.ZipFile(zip_path) as zf:
            for fn in ("font.otf", "contact_sheet.png"):
                with open(os.path.join(folder, fn), "wb") as f:
                    f.write(zf.read(fn))
        return [zip_path, os.path.join(folder, "font.otf"), os.path.join(folder, "contact_sheet.png")]

    # ------------------------------------------------------------ candidate switch

    def candidate_choices(self, char, state):
        """The pool of one glyph of the current font, for the candidate list."""
        cur = state.get("current") if state else None
        if cur is None or not char or char not in cur["result"].pool:
            return gr.update(choices=[], value=None)
        res = cur["result"]
        choices = []
        for i, x in enumerate(res.pool[char]):
            l1 = f"L1 {x.l1:.4f}" if x.stage == "fine" else ("L1 at 64² " + f"{x.l1:.4f}" if x.stage == "coarse"
                                                              else "unrefined")
            mark = " · chosen" if i == res.choice.get(char) else ""
            choices.append((f"{i + 1}. {x.label()} · {l1} · {x.commands} commands{mark}", i))
        return gr.update(choices=choices, value=res.choice.get(char))

    def use_candidate(self, char, index, text, state):
        """Switch one glyph of the current font to another candidate; the downloads follow."""
        cur = state.get("current") if state else None
        if cur is None:
            raise Refused("generate a font first")
        if index is None or not char:
            raise Refused("choose a glyph and one of its candidates")
        res = cur["result"]
        if not res.refined:
            raise Refused("candidates can be switched once the glyphs are refined")
        self.studio.choose(res, char, int(index))
        files = self._files(res, cur["name"], cur["extra"])
        x = res.pool[char][int(index)]
        out = self._outputs(state, text, files=files,
                            status=f"**{char}** now uses candidate {int(index) + 1}: {x.label()} "
                                   f"(L1 {x.l1:.4f}, {x.commands} commands).")
        out[self.c["cand"]] = self.candidate_choices(char, state)
        return out

    def _guard_call(self, fn, *args):
        try:
            return fn(*args)
        except Exception as e:  # noqa: BLE001
            msg = _message(e)
            gr.Warning(msg)
            return {self.c["status"]: f"⚠️ **Not done:** {msg}"}

    def _prune(self, max_age_s: float = 3600.0):
        """Drop this app's download folders older than an hour: Gradio serves its own
        copies, and a long-running studio must not fill the disk."""
        now = time.time()
        for d in glob.glob(os.path.join(self.work, "*")):
            try:
                if now - os.path.getmtime(d) > max_age_s:
                    shutil.rmtree(d, ignore_errors=True)
            except OSError:
                pass

    def _guard(self, gen, uploads=()):
        """Run a generating callback; a refusal becomes a message, results stay on screen.
        Upload paths in a message are cut to the file's own name: the person never saw
        the server's temporary folders."""
        try:
            yield from gen
        except Exception as e:  # noqa: BLE001 — the server stays up whatever an input does
            msg = _message(e)
            for path in uploads:
                if path:
                    msg = msg.replace(str(path), os.path.basename(str(path)))
            gr.Warning(msg)
            yield {self.c["status"]: f"⚠️ **Not done:** {msg}"}

    def fewshot_svg(self, files, chars, refine, seed, samples, text, state, progress=gr.Progress()):
        def run():
            paths = [f if isinstance(f, str) else getattr(f, "name", str(f)) for f in (files or [])]
            if not paths:
                raise Refused("upload 1 to 8 SVG files, one glyph each")
            if len(paths) > MAX_REFERENCES:
                raise Refused(f"{len(paths)} files: give at most {MAX_REFERENCES} reference glyphs")
            for p in paths:
                _check_size(p, "glyph file")
            spec = re.sub(r"[\s,]+", "", chars or "")
            per_file = None
            if spec:
                if len(spec) != len(paths):
                    raise Refused(f"{len(spec)} characters for {len(paths)} files: give one per file, in order "
                                  "(? takes the file name's), or leave the box empty")
                per_file = [None if c == "?" else c for c in spec]
            refs = self.studio.references_from_svg(paths, per_file)
            z = self.studio.encode(refs)
            yield from self._generate(state, z, refs, "Few-shot (SVG)", f"{len(paths)} SVG file(s)",
                                      {"references_from": "svg"}, refine, seed, samples, text, progress)

        yield from self._guard(run(), [f if isinstance(f, str) else getattr(f, "name", "") for f in (files or [])])

    def fewshot_font(self, file, chars, refine, seed, samples, text, state, progress=gr.Progress()):
        def run():
            path = file if isinstance(file, str) else getattr(file, "name", None)
            if not path:
                raise Refused("upload a font file (TTF, OTF, TTC or Type 1)")
            _check_size(path, "font file")
            yield from self._fewshot_path(path, os.path.basename(path), chars, refine, seed, samples, text, state,
                                          progress)

        yield from self._guard(run(), [file if isinstance(file, str) else getattr(file, "name", "")])

    def fewshot_example(self, example, chars, refine, seed, samples, text, state, progress=gr.Progress()):
        def run():
            if example not in self.examples:
                raise Refused(f"no example font named '{example}'")
            yield from self._fewshot_path(self.examples[example], example, chars, refine, seed, samples, text,
                                          state, progress)

        yield from self._guard(run())

    def _fewshot_path(self, path, label, chars, refine, seed, samples, text, state, progress):
        chars = "".join(c for c in CHARS if c in (chars or []))
        if not 1 <= len(chars) <= MAX_REFERENCES:
            raise Refused(f"tick 1 to {MAX_REFERENCES} reference characters, not {len(chars)}")
        refs = self.studio.references_from_font(path, chars)
        z = self.studio.encode(refs)
        yield from self._generate(state, z, refs, f"Few-shot ({refs.source})", label,
                                  {"references_from": label}, refine, seed, samples, text, progress)

    def reconstruct(self, font, refine, seed, samples, text, state, progress=gr.Progress()):
        def run():
            z = self._latent(font, state)
            short = font[len(GENERATED):] if font.startswith(GENERATED) else font
            yield from self._generate(state, z, None, f"{short} (re-drawn)", "its code on the style map",
                                      {"reconstruct": short}, refine, seed, samples, text, progress)

        yield from self._guard(run())

    def interpolate(self, a, b, t, refine, seed, samples, text, state, progress=gr.Progress()):
        def run():
            t_ = float(t)
            if not 0.0 <= t_ <= 1.0:
                raise Refused(f"λ must be within 0 and 1, not {t_}")
            z = P.interpolate(self._latent(a, state), self._latent(b, state), t_)
            yield from self._generate(state, z, None, f"Interpolation λ={t_:.2f}", f"{a} → {b}",
                                      {"interpolation": {"a": a, "b": b, "t": t_}}, refine, seed, samples, text,
                                      progress)

        yield from self._guard(run())

    def random_font(self, seed, temperature, refine, samples, text, state, progress=gr.Progress()):
        def run():
            temp = float(temperature)
            if not 0.0 < temp <= 3.0:
                raise Refused(f"temperature must be within 0 and 3, not {temp}")
            z = P.random_latent(self.studio.cfg.latent, int(seed), temp)
            yield from self._generate(state, z, None, f"Random seed {int(seed)} T={temp:g}", "the latent prior",
                                      {"random": {"seed": int(seed), "temperature": temp}}, refine, seed, samples,
                                      text, progress)

        yield from self._guard(run())

    # ------------------------------------------------------------------ cheap paths

    def _word_chars(self, word: str) -> str:
        seen = []
        for c in word or "":
            if c in CHARS and c not in seen:
                seen.append(c)
        return "".join(seen) or CHARS

    def interp_preview(self, a, b, t, word, state):
        try:
            z = P.interpolate(self._latent(a, state), self._latent(b, state), float(t))
            chars = self._word_chars(word)
            images, outlines = self.studio.preview(z, chars)
            sheet = P.preview_sheet(images, outlines, chars, columns=13 if len(chars) > 13 else len(chars))
            line = ""
            if (word or "").strip():
                ts = P.typeset(outlines, self.studio.advances(z, outlines, None), word, em=40, max_width_em=24)
                line = f'<div class="dvf-tester">{ts.svg}</div>'
            return (f'<div class="dvf-live" data-t="{float(t):.3f}"><div class="dvf-live-head">λ = {float(t):.2f} · '
                    f'synthesized image | raw vector glyph (greedy, unrefined)</div>{line}{sheet}</div>')
        except Exception as e:  # noqa: BLE001
            return f'<div class="dvf-empty">⚠️ {_message(e)}</div>'

    def interp_strip(self, a, b, word, state):
        try:
            za, zb = self._latent(a, state), self._latent(b, state)
            text = "".join(c for c in (word or "") if c in CHARS or c == " ").strip() or "Hamburg"
            steps = P.interpolation_steps(self.studio, za, zb, 7, self._word_chars(text))
            return f'<div class="dvf-strip-wrap">{P.strip_svg(steps, text)}</div>'
        except Exception as e:  # noqa: BLE001
            return f'<div class="dvf-empty">⚠️ {_message(e)}</div>'

    def typeset(self, text, state):
        return self.tester(state, text)

    # ------------------------------------------------------------------ the map

    def select_font(self, name, state):
        state = dict(state)
        if name in self.index:
            state["selected"] = self.index[name]
        return state, self.map_value(state)

    def map_click(self, target, state, evt: gr.EventData):
        state = dict(state)
        idx = int(evt._data.get("index", 0))
        if idx >= 0:
            if not 0 <= idx < len(self.names):
                return {self.c["status"]: "⚠️ that point is not on the map"}
            name = self.names[idx]
            state["selected"] = idx
        else:
            gen = state["generated"]
            if not 0 <= -1 - idx < len(gen):
                return {self.c["status"]: "⚠️ that point is not on the map"}
            name = GENERATED + gen[-1 - idx]["name"]
        out = {self.c["state"]: state, self.c["map"]: self.map_value(state),
               self.c["status"]: f"Selected **{name}**."}
        if idx >= 0:
            out[self.c["selected"]] = name
        if target == TARGETS[1]:
            out[self.c["a"]] = gr.update(value=name, choices=self.font_choices(state))
        elif target == TARGETS[2]:
            out[self.c["b"]] = gr.update(value=name, choices=self.font_choices(state))
        return out

    def search(self, query, state):
        state = dict(state)
        q = (query or "").strip().lower()
        if not q or self.sm is None:
            state["highlight"] = []
            return state, self.map_value(state), gr.update(), ""
        hits = [i for i, n in enumerate(self.names) if q in n.lower()]
        state["highlight"] = hits[:200]
        if not hits:
            return state, self.map_value(state), gr.update(), f"No font on the map matches “{query}”."
        # the best hit: an exact name, else the shortest name containing the query
        exact = [i for i in hits if self.names[i].lower() == q]
        best = exact[0] if exact else min(hits, key=lambda i: len(self.names[i]))
        state["selected"] = best
        msg = f"{len(hits)} font(s) match “{query}”; selected **{self.names[best]}**."
        return state, self.map_value(state), self.names[best], msg

    def colour(self, field, state):
        state = dict(state)
        state["colour"] = field
        return state, self.map_value(state)

    def use_as(self, which, name, state):
        if not name:
            return gr.update(), "Choose a font first."
        return gr.update(value=name, choices=self.font_choices(state)), f"Interpolation {which} = **{name}**."

    # ------------------------------------------------------------------ layout

    def build(self) -> gr.Blocks:
        sm = self.sm
        c = self.c = {}
        a0 = self.names[0] if self.names else None
        b0 = None
        if sm is not None and len(sm) > 1:
            b0 = self.names[int(np.argmax(np.linalg.norm(sm.latents - sm.latents[0], axis=1)))]
        with gr.Blocks(title="DeepVecFont studio", delete_cache=(1800, 3600)) as demo:
            c["state"] = gr.State(_initial_state())
            gr.HTML('<div class="dvf-title"><h1>DeepVecFont studio</h1><p>Few-shot vector fonts: give a few '
                    'letters, get all 52 as images and as vector glyphs, refined and ready to install. Browse '
                    'the style map, blend two fonts, or draw a new one at random.</p></div>')
            with gr.Row(equal_height=False):
                with gr.Column(scale=3, min_width=480):
                    if sm is not None:
                        c["map"] = stylemap.style_map_component(sm)
                    else:
                        c["map"] = gr.HTML("<p>No style map: run <code>python -m model.data.style_map</code>.</p>")
                with gr.Column(scale=2, min_width=340):
                    c["search"] = gr.Textbox(label="Find a font on the map (Enter)", placeholder="e.g. Serif Bold",
                                             elem_id="search")
                    c["selected"] = gr.Dropdown(self.names, value=None, label="Selected font (click the map, or "
                                                "pick it here)", elem_id="selected-font", allow_custom_value=False)
                    with gr.Row():
                        c["recon"] = gr.Button("Generate this font", variant="secondary", elem_id="recon-btn",
                                               scale=2, min_width=140)
                        c["as_a"] = gr.Button("Use as A", scale=1, min_width=80)
                        c["as_b"] = gr.Button("Use as B", scale=1, min_width=80)
                    c["target"] = gr.Radio(TARGETS, value=TARGETS[0], label="A click on the map sets",
                                           elem_id="click-target")
                    c["colour"] = gr.Radio(list(stylemap.COLOUR_FIELDS), value="serif / sans / script",
                                           label="Colour the map by", elem_id="colour-by")
                    ready = "Ready. Upload reference glyphs below, or click a point on the map."
                    warnings = list(getattr(self.studio, "warnings", []))
                    c["status"] = gr.Markdown(" ".join(f"⚠️ {w}." for w in warnings) or ready,
                                              elem_id="status", elem_classes=["dvf-status"])
                    with gr.Accordion("Generation settings", open=False):
                        c["refine"] = gr.Checkbox(True, label="Refine the vector glyphs (slower, cleaner)",
                                                  elem_id="refine")
                        c["samples"] = gr.Slider(1, 64, value=20, step=1, label="Candidates per glyph (N_s)")
                        c["seed"] = gr.Number(0, precision=0, label="Sampling seed")
            with gr.Tabs():
                with gr.Tab("Few-shot", id="fewshot"):
                    with gr.Tabs():
                        with gr.Tab("SVG glyphs"):
                            with gr.Row():
                                c["svg_files"] = gr.File(file_count="multiple", file_types=[".svg"], type="filepath",
                                                         label="1 to 8 SVG files, one glyph each (A_.svg, a.svg, "
                                                               "uni0041.svg, glyph-b.svg …)", elem_id="svg-files",
                                                         scale=3)
                                with gr.Column(scale=2):
                                    c["svg_chars"] = gr.Textbox(
                                        label="Which letter each file is (optional)",
                                        placeholder="one per file in upload order, ? = from its name",
                                        elem_id="svg-chars")
                                    c["svg_go"] = gr.Button("Generate from the SVG glyphs", variant="primary",
                                                            elem_id="svg-go")
                        with gr.Tab("Font file"):
                            with gr.Row():
                                c["font_file"] = gr.File(file_types=FONT_TYPES, type="filepath",
                                                         label="A TTF, OTF, TTC or Type 1 font", scale=2,
                                                         elem_id="font-file")
                                c["font_go"] = gr.Button("Generate from the ticked letters", variant="primary",
                                                         scale=1, elem_id="font-go")
                            c["font_chars"] = gr.CheckboxGroup(list(CHARS), value=list("ABab"),
                                                               label="Reference letters (1 to 8)",
                                                               elem_id="font-chars")
                        with gr.Tab("Example font"):
                            with gr.Row():
                                names = list(self.examples)
                                c["example"] = gr.Dropdown(names, value=names[0] if names else None,
                                                           label="Test-split fonts the model has not seen", scale=2)
                                c["example_go"] = gr.Button("Generate from the ticked letters", variant="primary",
                                                            scale=1)
                            c["example_chars"] = gr.CheckboxGroup(list(CHARS), value=list("ABab"),
                                                                  label="Reference letters (1 to 8)")
                with gr.Tab("Interpolation", id="interp"):
                    with gr.Row():
                        c["a"] = gr.Dropdown(self.names, value=a0, label="Font A", allow_custom_value=True,
                                             elem_id="font-a")
                        c["b"] = gr.Dropdown(self.names, value=b0, label="Font B", allow_custom_value=True,
                                             elem_id="font-b")
                        c["word"] = gr.Textbox("", label="Preview a word (empty: all 52 letters)",
                                               placeholder="e.g. Hamburg", elem_id="word")
                    with gr.Row():
                        c["t"] = gr.Slider(0, 1, value=0.5, step=0.01, label="λ (A → B): drag for a live preview; "
                                           "release for the refined font", elem_id="lambda", scale=4)
                        c["interp_go"] = gr.Button("Refine at λ", variant="primary", scale=1, elem_id="interp-go")
                    c["live"] = gr.HTML('<div class="dvf-empty">Choose A and B, then drag λ.</div>',
                                        elem_id="live-preview")
                    c["strip"] = gr.HTML("", elem_id="strip")
                with gr.Tab("Random", id="random"):
                    with gr.Row():
                        c["r_seed"] = gr.Number(1, precision=0, label="Seed", elem_id="random-seed")
                        c["r_temp"] = gr.Slider(0.1, 2.0, value=RANDOM_TEMPERATURE, step=0.05, label="Temperature (latent scale; 1 = N(0, I))")
                        c["r_go"] = gr.Button("Generate", variant="primary")
                        c["r_next"] = gr.Button("Another", elem_id="another")
            gr.HTML('<div class="dvf-section">The current font</div>')
            c["info"] = gr.Markdown("", elem_id="font-info")
            with gr.Row(equal_height=False):
                with gr.Column(scale=3):
                    c["text"] = gr.Textbox(DEFAULT_TEXT, lines=2, label="Type tester", elem_id="tester-text")
                    c["tester"] = gr.HTML(self.tester(_initial_state(), ""), elem_id="tester")
                with gr.Column(scale=1, min_width=260):
                    c["download"] = gr.DownloadButton("Download zip (52 SVGs, font.otf, contact sheet)",
                                                      visible=False, variant="primary", elem_id="download")
                    c["files"] = gr.File(label="Files", file_count="multiple", interactive=False, elem_id="files")
            with gr.Row(equal_height=True):
                c["char"] = gr.Dropdown(list(CHARS), value=None, label="Switch a glyph: letter", scale=1,
                                        min_width=120, elem_id="pick-char")
                c["cand"] = gr.Dropdown([], value=None, label="its candidates (source, L1 to the synthesized "
                                        "image, commands)", scale=4, elem_id="pick-cand")
                c["use"] = gr.Button("Use this candidate", scale=1, min_width=140, elem_id="pick-use")
            c["grid"] = gr.HTML('<div class="dvf-empty">No font yet.</div>', elem_id="glyph-grid")
            self._wire(demo)
        return demo

    def _wire(self, demo):
        c = self.c
        outs = [c[k] for k in ("state", "grid", "info", "status", "download", "files", "map", "tester", "a", "b")]
        settings = [c["refine"], c["seed"], c["samples"], c["text"], c["state"]]
        heavy = dict(outputs=outs, concurrency_id="generate", concurrency_limit=1)
        c["svg_go"].click(self.fewshot_svg, [c["svg_files"], c["svg_chars"]] + settings, api_name="fewshot_svg",
                          **heavy)
        c["font_go"].click(self.fewshot_font, [c["font_file"], c["font_chars"]] + settings, api_name="fewshot_font",
                           **heavy)
        c["example_go"].click(self.fewshot_example, [c["example"], c["example_chars"]] + settings,
                              api_name="fewshot_example", **heavy)
        c["recon"].click(self.reconstruct, [c["selected"]] + settings, api_name="reconstruct", **heavy)
        interp_in = [c["a"], c["b"], c["t"]] + settings
        c["interp_go"].click(self.interpolate, interp_in, api_name="interpolate", **heavy)
        c["t"].release(self.interpolate, interp_in, api_name=False, trigger_mode="always_last", **heavy)
        # the random font's seed draws both its code and its glyph samples, as the CLI's --seed
        random_in = [c["r_seed"], c["r_temp"], c["refine"], c["samples"], c["text"], c["state"]]
        c["r_go"].click(self.random_font, random_in, api_name="random_font", **heavy)
        c["r_next"].click(lambda s: int(s or 0) + 1, c["r_seed"], c["r_seed"], api_name=False,
                          queue=False).then(self.random_font, random_in, api_name=False, **heavy)

        live = dict(outputs=c["live"], concurrency_id="preview", concurrency_limit=1, show_progress="hidden",
                    trigger_mode="always_last")
        preview_in = [c["a"], c["b"], c["t"], c["word"], c["state"]]
        c["t"].change(self.interp_preview, preview_in, api_name="interp_preview", **live)
        for comp in (c["a"], c["b"], c["word"]):
            comp.change(self.interp_preview, preview_in, api_name=False, **live)
            comp.change(self.interp_strip, [c["a"], c["b"], c["word"], c["state"]], c["strip"],
                        api_name="interp_strip" if comp is c["a"] else False,
                        concurrency_id="preview", concurrency_limit=1, trigger_mode="always_last")

        c["char"].change(self.candidate_choices, [c["char"], c["state"]], c["cand"], api_name="candidates")
        c["use"].click(lambda ch, i, t, s: self._guard_call(self.use_candidate, ch, i, t, s),
                       [c["char"], c["cand"], c["text"], c["state"]], outs + [c["cand"]], api_name="use_candidate",
                       concurrency_id="generate", concurrency_limit=1)
        c["text"].change(self.typeset, [c["text"], c["state"]], c["tester"], api_name="typeset",
                         trigger_mode="always_last", show_progress="hidden")
        c["selected"].input(self.select_font, [c["selected"], c["state"]], [c["state"], c["map"]],
                            api_name="select_font")
        c["search"].submit(self.search, [c["search"], c["state"]], [c["state"], c["map"], c["selected"], c["status"]],
                           api_name="search")
        c["colour"].change(self.colour, [c["colour"], c["state"]], [c["state"], c["map"]], api_name="colour")
        if self.sm is not None:
            c["map"].click(self.map_click, [c["target"], c["state"]],
                           [c["state"], c["map"], c["selected"], c["status"], c["a"], c["b"]], api_name=False)
        c["as_a"].click(lambda n, s: self.use_as("A", n, s), [c["selected"], c["state"]], [c["a"], c["status"]],
                        api_name=False)
        c["as_b"].click(lambda n, s: self.use_as("B", n, s), [c["selected"], c["state"]], [c["b"], c["status"]],
                        api_name=False)
        demo.load(self.interp_preview, preview_in, c["live"], api_name=False)
        demo.load(self.interp_strip, [c["a"], c["b"], c["word"], c["state"]], c["strip"], api_name=False)


CSS = """
.gradio-container { max-width: 1480px !important; }
.dvf-title h1 { margin: 0 0 2px 0; font-size: 26px; }
.dvf-title p { margin: 0; color: #5c6370; }
.dvf-section { font-size: 13px; font-weight: 600; text-transform: uppercase; letter-spacing: .06em; color: #5c6370;
  border-top: 1px solid #e3e6ec; padding-top: 10px; }
.dvf-grid-legend { font-size: 12px; color: #5c6370; margin: 4px 0 8px; }
.dvf-grid { display: grid; grid-template-columns: repeat(auto-fill, minmax(232px, 1fr)); gap: 8px; }
.dvf-cell { border: 1px solid #e3e6ec; border-radius: 8px; padding: 4px 6px 6px; background: white; }
.dvf-cell.dvf-ref { border: 2px solid #d9480f; background: #fff8f3; }
.dvf-cell-head { font-size: 13px; display: flex; gap: 8px; align-items: baseline; }
.dvf-cell-head span { color: #d9480f; font-size: 11px; font-weight: 600; text-transform: uppercase; }
.dvf-panels { display: flex; gap: 4px; }
.dvf-panels img, .dvf-panels svg, .dvf-wait { width: 72px; height: 72px; border: 1px solid #eef0f4;
  border-radius: 4px; background: white; }
.dvf-wait { display: flex; align-items: center; justify-content: center; color: #8a919e; font-size: 11px; }
.dvf-empty { color: #8a919e; padding: 12px; }
.dvf-tester svg { max-width: 100%; height: auto; }
.dvf-tester { background: white; border: 1px solid #e3e6ec; border-radius: 8px; padding: 6px; overflow-x: auto; }
.dvf-live svg.dvf-preview { max-width: 100%; height: auto; }
.dvf-live-head { font-size: 12px; color: #5c6370; margin-bottom: 4px; }
.dvf-strip-wrap svg { max-width: 100%; height: auto; }
.dvf-note { font-size: 12px; color: #8a919e; }
.dvf-src { margin-left: auto; font-size: 10px; font-style: normal; padding: 0 5px; border-radius: 6px;
  background: #eef0f4; color: #3b4252; }
.dvf-src-model { background: #e7f0ff; } .dvf-src-nearest { background: #eaf7ea; } .dvf-src-trace { background: #fff1e0; }
.dvf-status { background: #f3f6fb; border-radius: 8px; padding: 2px 10px; min-height: 40px; }
"""


THEME = gr.themes.Soft()  # its fonts ship with Gradio: nothing is fetched from the web


def build(studio, work_dir: str | None = None) -> tuple[gr.Blocks, dict]:
    """The Blocks and what ``launch`` needs besides (css, head-free: scripts ride on the map)."""
    app = StudioApp(studio, work_dir)
    demo = app.build()
    demo.queue(default_concurrency_limit=1, max_size=64)
    return demo, {"css": CSS, "allowed_paths": [stylemap.PLOTLY_JS, app.work], "theme": THEME}
