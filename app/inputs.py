"""The page's number and choice inputs: Gradio's own, drawn by the same front-end code
(``is_template``), that turn down what the page would never send — a value of the wrong
kind (nothing, text, a list), a choice not on the list — with one line naming the field
(a gr.Error). Gradio's own checks answer with a paragraph on the component's index and a
Python exception, or with the whole list of choices (hundreds of example fonts). Values
that pass go on to Gradio's bounds checks, then to the handlers' (``app.checks``: NaN,
±inf, fractions, lengths).

(Gradio writes a type stub, inputs.pyi, beside this module at import: app/.gitignore
keeps it out of the repository.)"""
from __future__ import annotations

import html

import gradio as gr

from .checks import quoted


def _field(component) -> str:
    label = str(component.label or component.elem_id or "this field")
    return label.split(":")[0].strip()


def _kind(payload) -> str:
    return "nothing" if payload is None else type(payload).__name__


def _refuse(component, problem: str):
    raise gr.Error(html.escape(f"{_field(component)}: {problem}", quote=False), print_exception=False)


def _choice(component, value):
    values = [v for _, v in component.choices]
    if value not in values:
        _refuse(component, f"{quoted(value)} is not one of its {len(values):,} choices")


def _number(component, payload, allow_none: bool):
    if payload is None and allow_none:
        return
    if isinstance(payload, bool) or not isinstance(payload, (int, float)):
        _refuse(component, f"give a number, not {_kind(payload)}")


class Number(gr.Number):
    is_template = True

    def preprocess(self, payload):
        _number(self, payload, allow_none=True)
        return super().preprocess(payload)


class Slider(gr.Slider):
    is_template = True

    def preprocess(self, payload):
        _number(self, payload, allow_none=False)
        return super().preprocess(payload)


class CheckboxGroup(gr.CheckboxGroup):
    """Nothing ticked may also arrive as None."""

    is_template = True

    def preprocess(self, payload):
        if payload is None:
            payload = []
        if not isinstance(payload, list):
            _refuse(self, f"give a list of choices, not {_kind(payload)}")
        for value in payload:
            _choice(self, value)
        return super().preprocess(payload)


class Dropdown(gr.Dropdown):
    """One choice of a list (``allow_custom_value``: any text, for the handler to check; its
    choices are then a hint, not the API schema's enum)."""

    is_template = True

    def api_info(self):
        if self.allow_custom_value and not self.multiselect:
            return {"type": "string"}
        return super().api_info()

    def preprocess(self, payload):
        if payload is not None and not self.allow_custom_value and not self.multiselect:
            _choice(self, payload)
        return super().preprocess(payload)


class Radio(gr.Radio):
    is_template = True

    def preprocess(self, payload):
        if payload is not None:
            _choice(self, payload)
        return super().preprocess(payload)
