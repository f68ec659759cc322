"""The page's look: the stylesheet of the fragments in ``app.html`` and the Gradio theme.
(The style map's own CSS rides on its component, in ``app.map``.)"""
import gradio as gr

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
.dvf-placement-glyphs { overflow-x: auto; }
.dvf-placement-notes { color: #5b6270; font-size: 12px; margin: 6px 0 0 18px; }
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
.dvf-inspect-big { display: flex; gap: 10px; flex-wrap: wrap; }
.dvf-inspect-big figure, .dvf-thumb { margin: 0; text-align: center; font-size: 11px; color: #5c6370; }
.dvf-inspect-big img, .dvf-inspect-big svg { width: 240px; height: 240px; border: 1px solid #e3e6ec;
  border-radius: 6px; background: white; }
.dvf-inspect-head { font-size: 12px; color: #5c6370; margin: 8px 0 4px; }
.dvf-thumbs { display: flex; flex-wrap: wrap; gap: 6px; }
.dvf-thumb svg { width: 64px; height: 64px; border: 1px solid #eef0f4; border-radius: 4px; background: white; }
.dvf-thumb.dvf-chosen svg { border: 2px solid #2f6fde; }
.dvf-thumb, .dvf-kept { cursor: pointer; }
.dvf-thumb.dvf-picked svg { outline: 2px dashed #f08c00; }
.dvf-kept { margin: 0; padding: 4px 6px; border: 1px solid #e3e6ec; border-radius: 6px; background: white;
  text-align: center; font-size: 11px; color: #3b4252; }
.dvf-kept-letters { display: flex; gap: 2px; justify-content: center; }
.dvf-kept svg { width: 40px; height: 40px; }
.dvf-kept.dvf-chosen { border: 2px solid #2f6fde; }
"""

THEME = gr.themes.Soft()  # its fonts ship with Gradio: nothing is fetched from the web
