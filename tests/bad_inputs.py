"""The bad-input corpus: hostile and broken inputs made on the spot (no binary blobs in the
repository), each with the part of the message that must name its problem.

``cli_cases(root, fonts)`` lays the files out under ``root`` and returns the cases for
``python -m model.generate``; ``python tests/bad_inputs.py DIR`` writes them to DIR to try
by hand. A case is (name, argv without the checkpoint options, words the one-line error
must contain — or None for a case that must succeed).
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass

BILLION_LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>
<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"><text>&d;</text></svg>"""
SQUARE = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">'
          '<path d="M100 900 L900 900 L900 100 L100 100 Z"/></svg>')
NAN_PATH = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">'
            '<path d="M100 nan L900 900 L900 100 Z"/></svg>')


@dataclass
class Case:
    name: str
    argv: list
    expect: list | None  # words the error line must contain (lower case), None: must succeed


def _files(root: str, fonts: dict, make: bool) -> dict:
    """The broken files, made fresh (unless ``make`` is false): name → path."""
    p = {k: os.path.join(root, k) for k in (
        "a_file", "text.ttf", "truncated.ttf", "fifo.ttf", "dir.ttf", "bomb", "nan", "plain",
        "huge", "svgdir", "star", "square", "ckpt_text.pt", "ckpt_junk.pt", "map_junk.npz", "busy_out",
        "width1029.ttf", "extrabold190.ttf")}
    if not make:
        return p
    os.makedirs(root, exist_ok=True)
    open(p["a_file"], "w").write("a file, not a folder\n")
    open(p["text.ttf"], "w").write("this is a text file renamed .ttf\n")
    data = open(fonts["serif"], "rb").read()
    open(p["truncated.ttf"], "wb").write(data[: len(data) // 3])
    if not os.path.exists(p["fifo.ttf"]):
        os.mkfifo(p["fifo.ttf"])
    os.makedirs(p["dir.ttf"], exist_ok=True)
    for key, text in (("bomb", BILLION_LAUGHS), ("nan", NAN_PATH), ("plain", "not svg at all\n"),
                      ("star", SQUARE), ("square", SQUARE)):
        os.makedirs(p[key], exist_ok=True)
        name = {"star": "star.svg", "square": "A_.svg"}.get(key, "A_.svg")
        open(os.path.join(p[key], name), "w").write(text)
    os.makedirs(p["huge"], exist_ok=True)
    with open(os.path.join(p["huge"], "A_.svg"), "wb") as f:
        f.truncate(200 * 1024 * 1024)  # sparse: 200 MB that cost no disk
    os.makedirs(p["svgdir"], exist_ok=True)
    open(p["ckpt_text.pt"], "w").write("not a checkpoint\n")
    open(p["ckpt_junk.pt"], "wb").write(os.urandom(4096))
    open(p["map_junk.npz"], "wb").write(b"PK\x03\x04" + os.urandom(2048))
    _bogus_os2(fonts["serif"], p["width1029.ttf"], width=1029)
    _bogus_os2(fonts["serif"], p["extrabold190.ttf"], weight=190, style="ExtraBold")
    os.makedirs(os.path.join(p["busy_out"], "font.otf"), exist_ok=True)
    open(os.path.join(p["busy_out"], "notes.txt"), "w").write("the user's own file\n")
    return p


def _bogus_os2(src: str, path: str, width: int | None = None, weight: int | None = None,
               style: str | None = None) -> None:
    """A copy of ``src`` with an OS/2 value out of range (usWidthClass 1029) or one its style name
    contradicts (usWeightClass 190 in a font named ExtraBold), as some shipped fonts have."""
    from fontTools.ttLib import TTFont

    font = TTFont(src)
    if width is not None:
        font["OS/2"].usWidthClass = width
    if weight is not None:
        font["OS/2"].usWeightClass = weight
    if style is not None:
        for rec in font["name"].names:
            if rec.nameID in (2, 17):
                rec.string = style
            elif rec.nameID == 4:
                rec.string = f"{font['name'].getDebugName(1)} {style}"
    font.save(path)


def cli_cases(root: str, fonts: dict, make: bool = True) -> list[Case]:
    """``fonts``: {'serif': a real TTF}. Outputs go under ``root``/out-NAME."""
    p = _files(root, fonts, make)
    out = lambda name: os.path.join(root, f"out-{name}")  # noqa: E731
    serif = fonts["serif"]
    few = lambda name, *rest: ["few-shot", "--font", serif, "--out", out(name), *rest]  # noqa: E731
    svg = lambda key, name="A_.svg": os.path.join(p[key], name)  # noqa: E731
    return [
        # D1, D2: the output folder, checked first
        Case("out-is-a-file", ["few-shot", "--font", serif, "--out", p["a_file"]], ["--out", "not a folder"]),
        Case("out-parent-is-a-file", ["few-shot", "--font", serif, "--out", os.path.join(p["a_file"], "x")],
             ["--out"]),
        Case("out-unwritable", ["few-shot", "--font", serif, "--out", "/proc/dvf-no-such/out"], ["--out"]),
        Case("out-empty", ["few-shot", "--font", serif, "--out", ""], ["--out", "empty"]),
        Case("out-holds-other-files", ["few-shot", "--font", serif, "--out", p["busy_out"]], ["--out", "not empty"]),
        Case("out-name-too-long", ["few-shot", "--font", serif, "--out", os.path.join(root, "x" * 300)],
             ["--out", "too long"]),
        # D3: SVG files
        Case("svg-dev-zero", ["few-shot", "--svg", "/dev/zero", "--chars", "A", "--out", out("z")],
             ["not a regular file"]),
        Case("svg-directory", ["few-shot", "--svg", p["svgdir"], "--chars", "A", "--out", out("d")],
             ["not a regular file"]),
        Case("svg-huge", ["few-shot", "--svg", svg("huge"), "--chars", "A", "--out", out("h")], ["too large"]),
        Case("svg-not-svg", ["few-shot", "--svg", svg("plain"), "--chars", "A", "--out", out("p")], ["a_.svg"]),
        Case("svg-billion-laughs", ["few-shot", "--svg", svg("bomb"), "--chars", "A", "--out", out("b")], ["a_.svg"]),
        Case("svg-nan", ["few-shot", "--svg", svg("nan"), "--chars", "A", "--out", out("n")], ["number"]),
        Case("svg-no-character-name", ["few-shot", "--svg", svg("star", "star.svg"), "--out", out("s")],
             ["star.svg", "letter"]),
        Case("svg-missing", ["few-shot", "--svg", os.path.join(root, "nope.svg"), "--chars", "A", "--out", out("m")],
             ["nope.svg"]),
        # D4 and broken fonts
        Case("font-fifo", ["few-shot", "--font", p["fifo.ttf"], "--out", out("f")], ["not a regular file"]),
        Case("font-directory", ["few-shot", "--font", p["dir.ttf"], "--out", out("fd")], ["not a regular file"]),
        Case("font-text-file", ["few-shot", "--font", p["text.ttf"], "--out", out("t")], ["not a font"]),
        Case("font-truncated", ["few-shot", "--font", p["truncated.ttf"], "--out", out("tr")], ["damaged"]),
        Case("font-missing", ["few-shot", "--font", os.path.join(root, "nope.ttf"), "--out", out("nf")],
             ["nope.ttf"]),
        # D5: numbers
        Case("samples-0", few("s0", "--samples", "0"), ["--samples"]),
        Case("samples-negative", few("sn", "--samples", "-5"), ["--samples"]),
        Case("samples-huge", few("sh", "--samples", "100000"), ["--samples"]),
        Case("seq-temperature-nan", few("stn", "--seq-temperature", "nan"), ["--seq-temperature"]),
        Case("k-nearest-huge", few("kn", "--k-nearest", "100000"), ["--k-nearest"]),
        Case("fit-steps-negative", few("fs", "--fit-steps", "-3"), ["--fit-steps"]),
        Case("svg-scale-huge", ["few-shot", "--svg", svg("nan"), "--chars", "A", "--svg-scale", "9", "--out",
                                out("ss")], ["--svg-scale", "[0.5, 2]"]),
        Case("svg-shift-nan", ["few-shot", "--svg", svg("nan"), "--chars", "A", "--svg-shift", "nan", "--out",
                               out("sf")], ["--svg-shift"]),
        Case("svg-scale-without-svg", few("sw", "--svg-scale", "1.2"), ["--svg-scale", "--svg files"]),
        Case("compactness-inf", few("ci", "--compactness", "inf"), ["--compactness"]),
        Case("random-temperature-nan", ["random", "--temperature", "nan", "--out", out("rt")], ["--temperature"]),
        Case("random-temperature-negative", ["random", "--temperature", "-1", "--out", out("rn")], ["--temperature"]),
        Case("interpolate-t-nan", ["interpolate", "--a", serif, "--b", serif, "--t", "nan", "--out", out("it")],
             ["--t"]),
        Case("chars-empty", few("ce", "--chars", ""), ["--chars"]),
        Case("chars-not-in-the-set", few("cb", "--chars", "A€"), ["€"]),
        Case("sources-unknown", few("su", "--sources", "model,magic"), ["magic"]),
        Case("samples-nan", few("sx", "--samples", "nan"), ["--samples", "nan"]),
        Case("family-pattern-characters", few("fp", "--family", "Few-shot (SVG)"), ["--family", "letters"]),
        Case("family-too-long", few("fl", "--family", "A Family Name Far Longer Than Windows Takes"),
             ["--family", "31"]),
        Case("licences-unknown", few("lu", "--licences", "gpl"), ["--licences"]),
        # D6: the model's files
        Case("checkpoint-text", few("ct", "--checkpoint", p["ckpt_text.pt"]), ["checkpoint"]),
        Case("checkpoint-junk", few("cj", "--checkpoint", p["ckpt_junk.pt"]), ["checkpoint"]),
        Case("checkpoint-fifo", few("cf", "--checkpoint", p["fifo.ttf"]), ["not a regular file"]),
        Case("style-map-junk", few("sm", "--style-map", p["map_junk.npz"]), ["style map"]),
        Case("nearest-not-an-asset", few("na", "--nearest", "/etc/passwd"), ["--nearest"]),
        Case("nearest-junk-npz", few("nj", "--nearest", p["map_junk.npz"]), ["--nearest"]),
        Case("interpolate-unknown-name", ["interpolate", "--a", "No Such Font Anywhere", "--b", serif,
                                          "--out", out("iu")], ["no such font anywhere"]),
        # correct inputs next to them: these must work
        Case("few-shot-font-ok", few("ok", "--samples", "2", "--no-refine"), None),
        Case("few-shot-svg-ok", ["few-shot", "--svg", svg("square"), "--out", out("sq"), "--samples", "2",
                                 "--no-refine"], None),
        # OS/2 values no writer takes, clamped or read from the style name before the work
        Case("font-width-class-1029", ["few-shot", "--font", p["width1029.ttf"], "--out", out("w1029"), "--samples",
                                       "2", "--no-refine"], None),
        Case("font-weight-190-extrabold", ["few-shot", "--font", p["extrabold190.ttf"], "--out", out("w190"),
                                           "--samples", "2", "--no-refine"], None),
    ]


if __name__ == "__main__":
    for c in cli_cases(sys.argv[1], {"serif": "/usr/share/fonts/truetype/dejavu/DejaVuSerif.ttf"}):
        print(c.name, " ".join(c.argv))
