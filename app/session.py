"""One visitor's session: the dict kept in the page's ``gr.State`` and every change made to
it. Each change returns a new dict (Gradio compares the old and the new); nothing of a
session lives in a module or on the shared ``Studio``.

    id          a random name for the session's folder of downloads (``app.downloads``)
    current     the font on screen: {name, source, result (a Studio Result), extra, family (its
                files' family name)}, or None
    kept        the session's history: the last ``MAX_KEPT`` fonts as ``current`` holds them,
                oldest first, any of which can be put back on screen (``restore``)
    generated   the session's fonts, oldest first: {name, z, x, y, nearest}, the last
                ``MAX_GENERATED`` of them
    selected    the style map's selected point, highlight: its search hits
    colour      what colours the map, counter: the number of fonts made so far

A session ends when it has been idle for the app's session TTL (``app.expiry``): the dict
and the session's folder go; a later request starts again from ``initial()``.
"""
from __future__ import annotations

import uuid

import numpy as np

from . import map as stylemap

DEFAULT_COLOUR = "category"
MAX_GENERATED = 50
MAX_KEPT = 8  # whole results (every glyph's candidates) kept to go back to: a few MB each


def initial() -> dict:
    """A new session's dict (``gr.State`` calls this once per session)."""
    return {"id": uuid.uuid4().hex, "current": None, "generated": [], "kept": [], "selected": None,
            "highlight": [], "colour": DEFAULT_COLOUR, "counter": 0}


def current(state) -> dict | None:
    return state.get("current") if state else None


def current_result(state):
    cur = current(state)
    return cur["result"] if cur is not None else None


def numbered(state, name: str) -> tuple[dict, str]:
    """The next font's name, ``name #n``, n counting this session's fonts."""
    state = dict(state)
    state["counter"] += 1
    return state, f"{name} #{state['counter']}"


def with_font(state, name: str, z, xy, res, source: str, extra: dict, family: str | None = None) -> dict:
    """``res`` becomes the current font and a point ``xy`` of the map's generated fonts;
    ``family``: the name its files are written under (None: ``name`` less its "#n")."""
    state = dict(state)
    entry = {"name": name, "z": [float(v) for v in z], "x": xy[0], "y": xy[1], "nearest": [n for n, _ in res.closest]}
    state["generated"] = ([g for g in state["generated"] if g["name"] != name] + [entry])[-MAX_GENERATED:]
    state["current"] = {"name": name, "source": source, "result": res, "extra": extra, "family": family}
    state["kept"] = ([k for k in state.get("kept", []) if k["name"] != name] + [state["current"]])[-MAX_KEPT:]
    return state


def kept(state) -> list:
    """The session's history, newest first: the fonts ``restore`` can put back."""
    return list(reversed(state.get("kept", []))) if state else []


def restore(state, name: str) -> dict:
    """The kept font ``name`` becomes the current one again (``KeyError`` where the session keeps
    no font of that name: it was never made here, or is older than the last ``MAX_KEPT``)."""
    for k in state.get("kept", []):
        if k["name"] == name:
            state = dict(state)
            state["current"] = k
            return state
    raise KeyError(name)


def generated_names(state) -> list:
    """The session's fonts, newest first."""
    return [g["name"] for g in reversed(state["generated"])]


def generated_latent(state, name: str) -> np.ndarray | None:
    for g in state["generated"]:
        if g["name"] == name:
            return np.asarray(g["z"], np.float32)
    return None


def generated_at(state, k: int) -> str | None:
    """The name of the session's k-th font (oldest first), None where there is none."""
    gen = state["generated"]
    return gen[k]["name"] if 0 <= k < len(gen) else None


def select(state, index: int) -> dict:
    state = dict(state)
    state["selected"] = index
    return state


def highlight(state, hits: list, best: int | None = None) -> dict:
    state = dict(state)
    state["highlight"] = hits
    if best is not None:
        state["selected"] = best
    return state


def colour(state, field: str) -> dict:
    """Colour the map by ``field``, one of ``app.map.COLOUR_FIELDS`` (anything else: as it was)."""
    state = dict(state)
    if isinstance(field, str) and field in stylemap.COLOUR_FIELDS:
        state["colour"] = field
    return state


def map_value(state) -> str:
    """The style map component's value for this session."""
    gen = [{"name": g["name"], "x": g["x"], "y": g["y"], "nearest": g["nearest"]} for g in state["generated"]]
    return stylemap.value(state["colour"], state["selected"], state["highlight"], gen)
