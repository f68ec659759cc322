"""The style map on the page: a Plotly scatter of the training fonts' T-SNE positions in a
custom ``gr.HTML`` whose script forwards point clicks to Python (``gr.Plot`` has no click
events), hover cards with thumbnails fetched from the server, colouring by metadata,
search highlights and the session's generated fonts as marked points.

The points (positions, names, categories) travel once, fetched by the map's script from a
server function when it first draws (thousands of names: kept out of the page's config,
which every visitor loads before anything shows); the ``value`` is a small JSON of what
changes: colouring, selection, highlights, generated.
"""
from __future__ import annotations

import json
import os

import gradio as gr
import plotly

from model.report.preview import data_uri, thumb_png

PLOTLY_JS = os.path.join(os.path.dirname(plotly.__file__), "package_data", "plotly.min.js")

COLOUR_FIELDS = {
    "category": "serif",
    "weight": "weight",
    "italic": "italic",
    "width": "width",
    "none": "none",
}


def _weight(w) -> str:
    try:
        w = int(w)
    except (TypeError, ValueError):
        return "unknown"
    for limit, name in ((250, "thin / extra light"), (350, "light"), (450, "regular"), (550, "medium"),
                        (650, "semibold"), (750, "bold")):
        if w < limit:
            return name
    return "heavy / black"


def _italic(a) -> str:
    try:
        return "italic / oblique" if abs(float(a)) > 0.5 else "upright"
    except (TypeError, ValueError):
        return "unknown"


def _width(w) -> str:
    try:
        w = int(w)
    except (TypeError, ValueError):
        return "unknown"
    return "condensed" if w < 5 else ("normal" if w == 5 else "expanded")


def _serif(h) -> str:
    return {"serif": "serif", "sans": "sans", "script": "script", "mono": "monospace"}.get(h or "", "unknown")


def points(style_map, categories=None) -> dict:
    """What the browser needs of every training font, categories as small integer codes.
    ``categories``: each font's Google Fonts category (``Library.categories``: the corpus'
    metadata, else measured); without it, the fonts' own PANOSE/name hints."""
    kinds = [categories.label(i) for i in range(len(style_map))] if categories is not None else \
        [_serif(m.get("serif_hint")) for m in style_map.meta]
    fields = {"serif": kinds,
              "weight": [_weight(m.get("weight_class")) for m in style_map.meta],
              "italic": [_italic(m.get("italic_angle")) for m in style_map.meta],
              "width": [_width(m.get("width_class")) for m in style_map.meta]}
    order = {"weight": ["thin / extra light", "light", "regular", "medium", "semibold", "bold", "heavy / black"],
             "serif": ["serif", "sans-serif", "sans", "display", "handwriting", "monospace", "script"],
             "width": ["condensed", "normal", "expanded"],
             "italic": ["upright", "italic / oblique"]}
    cats, codes = {}, {}
    for f, vals in fields.items():
        present = set(vals)
        names = [n for n in order[f] if n in present] + sorted(present - set(order[f]) - {"unknown"})
        if "unknown" in present:
            names.append("unknown")  # last, so it takes the palette's grey
        cats[f] = names
        codes[f] = [names.index(v) for v in vals]
    return {"x": [round(float(v), 3) for v in style_map.xy[:, 0]],
            "y": [round(float(v), 3) for v in style_map.xy[:, 1]],
            "names": style_map.names(), "categories": cats, "codes": codes, "ordinal": ["weight"]}


def value(colour: str = "serif", selected: int | None = None, highlight=(), generated=(), focus=None) -> str:
    """The component's changing part. ``generated``: [{name, x, y, kind, nearest: [names]}]."""
    return json.dumps({"colour": COLOUR_FIELDS.get(colour, colour), "selected": selected,
                       "highlight": [int(i) for i in highlight], "generated": list(generated), "focus": focus})


# The script runs once per page; ``draw`` runs again after every value change. Categories
# get one trace each so that Plotly's legend names them; the legend's clicks hide groups.
_JS = r"""
const COLOURS = ['#4363d8', '#e6194b', '#3cb44b', '#f58231', '#911eb4', '#0fa3b1', '#d6338a', '#9a6324'];
// an ordered field (weight: thin → black) takes a light-to-dark scale, so its order shows
const ORDINAL = ['#bcd3ee', '#8fb5e0', '#5f93cf', '#3b74bb', '#2357a0', '#133d80', '#0a2456'];
function hue(field, cat, c, n) {
  if (cat === 'unknown') return '#b8bfcc';
  if ((P.ordinal || []).includes(field)) {
    const known = P.categories[field].filter(x => x !== 'unknown').length;
    return ORDINAL[Math.round(c * (ORDINAL.length - 1) / Math.max(1, known - 1))];
  }
  return COLOURS[c % COLOURS.length];
}
const thumbCache = {};
let P = null, asked = false;  // the points, fetched once from the server
let drawn = null;  // what the plotted traces show (colouring, highlights, generated): the selection is no trace
// The selected font is a ring and its name laid over the plot (an element of the page placed
// by the axes' own data-to-pixel maps), so marking it costs no Plotly redraw: a trace would replot
// every point, and even a relayout of shapes takes 150-270 ms on this map.
let chosen = null;
function place(div) {
  const ring = element.querySelector('.dvf-map-ring');
  const fl = div._fullLayout;
  if (chosen == null || chosen < 0 || !P || chosen >= P.x.length || !fl || !fl.xaxis || !fl.xaxis.l2p) {
    ring.style.display = 'none';
    return;
  }
  const px = fl._size.l + fl.xaxis.l2p(P.x[chosen]), py = fl._size.t + fl.yaxis.l2p(P.y[chosen]);
  const inside = px >= fl._size.l && px <= fl._size.l + fl._size.w && py >= fl._size.t && py <= fl._size.t + fl._size.h;
  ring.style.display = inside ? 'block' : 'none';
  ring.style.left = px + 'px';
  ring.style.top = py + 'px';
  ring.querySelector('.dvf-ring-name').textContent = P.names[chosen];
}
function select(div, i) {
  chosen = i == null || i < 0 ? null : i;
  place(div);
  div.dataset.selected = chosen == null ? '' : String(chosen);
}
function card(i, name, extra) {
  const box = element.querySelector('.dvf-map-card');
  box.querySelector('.dvf-card-name').textContent = name;
  box.querySelector('.dvf-card-meta').textContent = extra || '';
  const img = box.querySelector('img');
  box.style.display = 'flex';
  if (i == null || i < 0) { img.style.display = 'none'; return; }
  const show = (uri) => { img.src = uri; img.style.display = 'block'; };
  if (thumbCache[i]) { show(thumbCache[i]); return; }
  img.style.display = 'none';
  server.thumb(i).then((uri) => { if (uri) { thumbCache[i] = uri; show(uri); } });
}
function draw() {
  const div = element.querySelector('.dvf-map-plot');
  if (!div || typeof Plotly === 'undefined') { setTimeout(draw, 100); return; }
  if (!P) {
    if (!asked) { asked = true; server.all_points().then((p) => { P = p; draw(); }); }
    return;
  }
  const v = JSON.parse(props.value || '{}');
  const field = v.colour || 'serif';
  const key = JSON.stringify([field, v.highlight || [], v.generated || []]);
  if (key === drawn && div._dvfBound) { select(div, v.selected); return; }
  const traces = [];
  if (field === 'none' || !P.codes[field]) {
    traces.push({x: P.x, y: P.y, text: P.names, customdata: P.x.map((_, i) => i), name: 'training fonts',
                 type: 'scatter', mode: 'markers', hovertemplate: '%{text}<extra></extra>',
                 marker: {size: 7, color: '#6b7a99', opacity: 0.75}});
  } else {
    const cats = P.categories[field];
    cats.forEach((cat, c) => {
      const idx = [];
      P.codes[field].forEach((code, i) => { if (code === c) idx.push(i); });
      traces.push({x: idx.map(i => P.x[i]), y: idx.map(i => P.y[i]), text: idx.map(i => P.names[i]),
                   customdata: idx, name: cat, type: 'scatter', mode: 'markers',
                   hovertemplate: '%{text}<br><i>' + cat + '</i><extra></extra>',
                   marker: {size: 7, opacity: 0.78, color: hue(field, cat, c, cats.length)}});
    });
  }
  const hl = v.highlight || [];
  if (hl.length) {
    traces.push({x: hl.map(i => P.x[i]), y: hl.map(i => P.y[i]), text: hl.map(i => P.names[i]), customdata: hl,
                 name: 'search hits', type: 'scatter', mode: 'markers', hovertemplate: '%{text}<extra>search</extra>',
                 marker: {size: 15, color: 'rgba(0,0,0,0)', line: {color: '#f08c00', width: 3}}});
  }
  const G = v.generated || [];
  if (G.length) {
    traces.push({x: G.map(g => g.x), y: G.map(g => g.y), text: G.map(g => g.name),
                 customdata: G.map((g, k) => -1 - k), name: 'generated', type: 'scatter', mode: 'markers+text',
                 textposition: 'bottom center', textfont: {size: 11, color: '#c92a2a'},
                 hovertemplate: '%{text}<extra>generated</extra>',
                 marker: {size: 16, symbol: 'star', color: '#fa5252', line: {color: '#7a0f0f', width: 1.5}}});
  }
  const layout = {margin: {l: 10, r: 10, t: 10, b: 10}, height: 460, hovermode: 'closest', dragmode: 'pan',
                  xaxis: {visible: false}, yaxis: {visible: false},
                  legend: {orientation: 'h', y: -0.02, font: {size: 11}}, plot_bgcolor: '#fbfcfe',
                  paper_bgcolor: 'rgba(0,0,0,0)', uirevision: 'keep'};
  Plotly.react(div, traces, layout, {displaylogo: false, responsive: true, scrollZoom: true,
                                     modeBarButtonsToRemove: ['select2d', 'lasso2d', 'toImage']});
  drawn = key;
  select(div, v.selected);
  div.dataset.generated = String(G.length);
  if (!div._dvfBound) {
    div._dvfBound = true;
    div.on('plotly_relayout', () => place(div));  // zoom, pan, resize: the ring follows its point
    div.on('plotly_relayouting', () => place(div));
    div.on('plotly_afterplot', () => place(div));
    div.on('plotly_click', (ev) => {
      const p = ev.points && ev.points[0];
      if (!p || p.customdata == null) return;
      if (p.customdata >= 0) select(div, p.customdata);  // marked at once; the server's answer agrees
      trigger('click', {index: p.customdata, name: p.text});
    });
    div.on('plotly_hover', (ev) => {
      const p = ev.points && ev.points[0];
      if (!p) return;
      const vv = JSON.parse(props.value || '{}');
      if (p.customdata < 0) {
        const g = (vv.generated || [])[-1 - p.customdata];
        card(null, p.text, g ? 'generated · nearest: ' + g.nearest.join(', ') : 'generated');
      } else {
        const f = vv.colour || 'serif';
        const cat = P.codes[f] ? P.categories[f][P.codes[f][p.customdata]] : '';
        card(p.customdata, p.text, cat);
      }
    });
  }
}
draw();
watch('value', draw);
"""

_CSS = """
.dvf-map-wrap { position: relative; border: 1px solid #e3e6ec; border-radius: 10px; background: #fbfcfe; }
.dvf-map-card { position: absolute; top: 8px; left: 8px; display: none; gap: 8px; align-items: center;
  background: white; border: 1px solid #d5d9e0; border-radius: 8px; padding: 6px 10px;
  box-shadow: 0 2px 8px rgba(0,0,0,.08); pointer-events: none; z-index: 5; max-width: 60%; }
.dvf-map-card img { height: 44px; max-width: 260px; image-rendering: auto; }
.dvf-card-name { font-weight: 600; font-size: 13px; color: #16181d; }
.dvf-card-meta { font-size: 11px; color: #5c6370; }
.dvf-map-ring { position: absolute; display: none; width: 20px; height: 20px; margin: -10px 0 0 -10px;
  border: 3px solid #111; border-radius: 50%; pointer-events: none; z-index: 4; box-sizing: border-box; }
.dvf-ring-name { position: absolute; bottom: 22px; left: 50%; transform: translateX(-50%); white-space: nowrap;
  font-size: 12px; color: #111; background: rgba(255,255,255,.85); padding: 0 3px; border-radius: 3px; }
"""

_TEMPLATE = ('<div class="dvf-map-wrap"><div class="dvf-map-plot" style="height:460px"></div>'
             '<div class="dvf-map-ring"><div class="dvf-ring-name"></div></div>'
             '<div class="dvf-map-card"><img alt="" /><div><div class="dvf-card-name"></div>'
             '<div class="dvf-card-meta"></div></div></div></div>')


def style_map_component(style_map, word=None, categories=None, elem_id: str = "style-map") -> gr.HTML:
    """The clickable map: ``.click`` carries ``{index, name}`` in ``gr.EventData`` (a negative
    index is the session's generated font ``-1 - index``). ``word(i)``: the hover card's
    picture of font i (a word set in it, a data URI; "" where it cannot), else its A a g
    thumbnail; ``categories``: as ``points`` takes them."""

    every = points(style_map, categories)  # the same for every page: made once

    def all_points(_=None):  # a server function always gets the call's one argument
        return every

    def thumb(i):
        i = int(i)
        if not 0 <= i < len(style_map):
            return ""
        shown = word(i) if word is not None else ""
        if shown or style_map.thumbs is None:
            return shown
        return data_uri(thumb_png(style_map.thumbs[i]))

    return gr.HTML(value(), html_template=_TEMPLATE, css_template=_CSS, js_on_load=_JS,
                   head=f'<script src="/gradio_api/file={PLOTLY_JS}"></script>',
                   server_functions=[all_points, thumb], elem_id=elem_id)
