"""python -m app [--host 127.0.0.1] [--port 7860] [--checkpoint PATH] [--style-map PATH] [--share]
                [--session-ttl SECONDS] [--work-dir DIR]

Starts the studio on the shipped checkpoint, bound to this machine only unless --host
says otherwise; a public Gradio share link only with --share. A visitor's session (its
fonts, its downloads) ends after --session-ttl seconds without a request."""
import argparse
import inspect
import os
import sys
import time

import httpx
import torch

from model import DEFAULT_CHECKPOINT, DEFAULT_NEAREST, DEFAULT_STYLE_MAP
from model.synthesis.studio import Studio

from .checks import MAX_UPLOAD_BYTES
from .expiry import DEFAULT_TTL_S, MIN_TTL_S
from .layout import build

PROBE_S = 120.0  # how long a start waits for its own page to answer


def launch(checkpoint: str, style_map: str | None, host: str = "127.0.0.1", port: int | None = 7860,
           share: bool = False, block: bool = True, nearest: str | None = None,
           session_ttl: float = DEFAULT_TTL_S, work_dir: str | None = None):
    """Load the model, build the page and serve it; → (demo, local url). ``work_dir``: where
    the downloads are written (default: a new temporary folder)."""
    # Half the cores for torch: generation runs in one queue and the live previews in
    # another, so a refinement never starves the slider (2 cores: one each).
    torch.set_num_threads(max(1, (os.cpu_count() or 2) // 2))
    studio = Studio(checkpoint, style_map, nearest=nearest or DEFAULT_NEAREST)
    demo, kw = build(studio, work_dir, session_ttl)
    # Gradio's own check that the page is reachable gives up at one 3 s timeout (a busy machine
    # failed the start with "When localhost is not accessible…"): skipped, and ours waits longer
    if "_frontend" in inspect.signature(demo.launch).parameters:
        kw["_frontend"] = False
    _, url, _ = demo.launch(server_name=host, server_port=port, share=share, prevent_thread_lock=True,
                            max_file_size=MAX_UPLOAD_BYTES, show_error=True, **kw)
    if not serving(url):
        print(f"warning: {url} did not answer within {PROBE_S:g} s; the studio goes on starting", file=sys.stderr)
    if block:
        demo.block_thread()
    return demo, url


def serving(url: str, within_s: float = PROBE_S, timeout_s: float = 10.0) -> bool:
    """Whether the server at ``url`` answers (any HTTP status) within ``within_s``, each try
    given ``timeout_s`` (a busy machine answers late, not never)."""
    end = time.monotonic() + within_s
    while True:
        try:
            httpx.head(url, timeout=timeout_s)
            return True
        except httpx.HTTPError:
            if time.monotonic() >= end:
                return False
            time.sleep(0.5)


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m app", description="DeepVecFont studio (web app)")
    p.add_argument("--host", default="127.0.0.1", help="address to bind (default: this machine only)")
    p.add_argument("--port", type=int, default=7860)
    p.add_argument("--checkpoint", default=DEFAULT_CHECKPOINT)
    p.add_argument("--style-map", default=DEFAULT_STYLE_MAP)
    p.add_argument("--nearest", default=DEFAULT_NEAREST,
                   help="the training fonts' outlines, for the nearest-font candidates")
    p.add_argument("--share", action="store_true", help="ask Gradio for a public share link")
    p.add_argument("--session-ttl", type=float, default=DEFAULT_TTL_S, metavar="SECONDS",
                   help=f"end a session (its fonts, its files) after this long without a request "
                        f"(default {DEFAULT_TTL_S:g}, at least {MIN_TTL_S:g})")
    p.add_argument("--work-dir", default=None, help="where the downloads are written (default: a new temporary folder)")
    return p


def main(argv=None):
    a = parser().parse_args(argv)
    if not os.path.exists(a.checkpoint):
        print(f"error: no checkpoint at {a.checkpoint}; train one with `python -m model.train` "
              "or pass --checkpoint (see the README)", file=sys.stderr)
        return 2
    if not a.session_ttl >= MIN_TTL_S:
        print(f"error: --session-ttl must be at least {MIN_TTL_S:g} seconds", file=sys.stderr)
        return 2
    launch(a.checkpoint, a.style_map, a.host, a.port, a.share, nearest=a.nearest, session_ttl=a.session_ttl,
           work_dir=a.work_dir)
    return 0


if __name__ == "__main__":
    sys.exit(main())
