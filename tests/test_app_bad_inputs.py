"""The app's bad-input corpus: hostile and broken inputs sent with gradio_client to the real
studio (the tiny checkpoint, launched here on 127.0.0.1). Each case ends in a clear
one-line error shown to the person — the status line or preview that says "⚠️", or
Gradio's own error (gr.Error) for a value the page's components turn down — or in a
correct result; never a traceback, a 500 or a hang (every call has a timeout). Font names
are never opened as paths: nothing of /etc/shadow, a FIFO or a 200 MB file is read. After
the corpus the studio still serves. Every file is made here (no binary blobs)."""
from __future__ import annotations

import html
import json
import os
import urllib.error
import urllib.request

import httpx
import pytest

from conftest import served

from model.outline.glyph import CHARS, path_data, svg_document, svg_filename

gradio_client = pytest.importorskip("gradio_client")
Client, handle_file = gradio_client.Client, gradio_client.handle_file

pytestmark = pytest.mark.slow  # the app on the session's trained tiny checkpoint

TIMEOUT_S = 120
A, B = "DejaVu Sans", "DejaVu Serif"  # fonts on the tiny checkpoint's map
SECRETS = ("root:", "/tmp/gradio")  # /etc/shadow's and /etc/passwd's first bytes; Gradio's folders
LAUGHS = """<?xml version="1.0"?>
<!DOCTYPE svg [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
<!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;"><!ENTITY d "&c;&c;&c;&c;&c;&c;&c;&c;&c;&c;">]>
<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"><text>&d;</text></svg>"""
EXTERNAL = ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY x SYSTEM "file:///etc/shadow">]>'
            '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1 1"><text>&x;</text></svg>')
SQUARE = ('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 1000 1000">'
          '<path d="M100 900 L900 900 L900 100 L100 100 Z"/></svg>')


@pytest.fixture(scope="module")
def studio(tiny_checkpoint, tiny_nearest):
    with served(*tiny_checkpoint, nearest=tiny_nearest) as (demo, url):
        yield url, demo


@pytest.fixture(scope="module")
def client(studio):
    return Client(studio[0], verbose=False)


@pytest.fixture(scope="module")
def files(tmp_path_factory, dejavu_serif):
    """name → path of every hostile or broken file of the corpus, made fresh."""
    from model.outline.fonts import open_font

    d = tmp_path_factory.mktemp("app_bad")
    p = {"fifo": str(d / "fifo.ttf"), "dir": str(d / "folder.ttf"), "sparse": str(d / "sparse.ttf")}
    os.mkfifo(p["fifo"])
    os.makedirs(p["dir"])
    with open(p["sparse"], "wb") as f:
        f.truncate(200 * 1024 * 1024)  # 200 MB that cost no disk
    (d / "text.ttf").write_text("this is a text file renamed .ttf\n")
    data = open(dejavu_serif, "rb").read()
    (d / "truncated.ttf").write_bytes(data[: len(data) // 3])
    (d / "empty.ttf").write_bytes(b"")
    for key, text in (("laughs", LAUGHS), ("external", EXTERNAL), ("plain", "a shopping list\n")):
        (d / key).mkdir()
        (d / key / "A_.svg").write_text(text)
        p[key] = str(d / key / "A_.svg")
    (d / "star.svg").write_text(SQUARE)
    face = open_font(dejavu_serif)[0]
    (d / "nine").mkdir()
    nine = []
    for c in CHARS[:9]:
        q = d / "nine" / svg_filename(c)
        q.write_text(svg_document(path_data(face.outline(c))))
        nine.append(str(q))
    p.update({k: str(d / f"{k}.ttf") for k in ("text", "truncated", "empty")})
    p.update({"star": str(d / "star.svg"), "nine": nine})
    return p


def _settings(text=""):
    return [False, 0, 2, text]  # refine, seed, samples, type tester text


def _few(text=""):
    return _settings(text) + [False]  # few-shot also sends "regenerate the references"


NAMING = ["", "ofl"]  # a generation's last inputs: the font name (empty: the default) and the licence switch


def _svgs(paths):
    return [handle_file(q) for q in paths]


# (name, endpoint, inputs from the files, words the one-line error must hold — None: must succeed)
CASES = [
    # A1: a font name is looked up, never opened; the same for every endpoint that takes one
    ("preview-etc-shadow", "/interp_preview", lambda p: ["/etc/shadow", B, 0.5, ""],
     ["no font named", "/etc/shadow", "style map", "session"]),
    ("preview-dev-zero", "/interp_preview", lambda p: ["/dev/zero", B, 0.5, ""], ["no font named"]),
    ("preview-fifo", "/interp_preview", lambda p: [p["fifo"], B, 0.5, ""], ["no font named"]),
    ("preview-directory", "/interp_preview", lambda p: [A, p["dir"], 0.5, ""], ["no font named"]),
    ("preview-traversal", "/interp_preview", lambda p: ["../../etc/passwd", B, 0.5, ""], ["no font named"]),
    ("preview-sparse-200mb", "/interp_preview", lambda p: [p["sparse"], B, 0.5, ""], ["no font named"]),
    ("preview-not-this-sessions", "/interp_preview", lambda p: ["★ Random seed 1 T=1 #1", B, 0.5, ""],
     ["no font named", "random seed 1"]),
    ("strip-fifo", "/interp_strip", lambda p: [p["fifo"], B, "Ab"], ["no font named"]),
    ("strip-etc-shadow", "/interp_strip", lambda p: [A, "/etc/shadow", "Ab"], ["no font named"]),
    ("interpolate-etc-shadow", "/interpolate", lambda p: ["/etc/shadow", B, 0.5, *_settings()], ["no font named"]),
    ("interpolate-fifo", "/interpolate", lambda p: [A, p["fifo"], 0.5, *_settings()], ["no font named"]),
    ("reconstruct-etc-passwd", "/reconstruct", lambda p: ["/etc/passwd", *_settings()], ["no font named"]),
    ("reconstruct-sparse", "/reconstruct", lambda p: [p["sparse"], *_settings()], ["no font named"]),
    ("example-etc-passwd", "/fewshot_example", lambda p: ["/etc/passwd", ["A"], *_settings()],
     ["not one of its"]),
    ("example-traversal", "/fewshot_example", lambda p: ["../../etc/passwd", ["A"], *_settings()],
     ["not one of its"]),
    ("example-fifo", "/fewshot_example", lambda p: [p["fifo"], ["A"], *_settings()], ["not one of its"]),
    ("candidates-path", "/candidates", lambda p: ["/etc/passwd"], ["not one of its"]),
    ("use-candidate-path", "/use_candidate", lambda p: ["g", "/etc/passwd", ""], ["not one of its"]),
    ("colour-path", "/colour", lambda p: ["/etc/passwd"], ["not one of its"]),
    ("select-path", "/select_font", lambda p: ["/etc/passwd"], None),  # ignored: the map stays as it was
    ("ticked-path", "/fewshot_example", lambda p: ["Gamaliel", ["/etc"], *_settings()], ["not one of its"]),
    # A3: every free text has a length limit, checked before any work
    ("preview-word-48k", "/interp_preview", lambda p: [A, B, 0.5, "x" * 48000], ["preview word", "at most 64"]),
    ("strip-word-48k", "/interp_strip", lambda p: [A, B, "x" * 48000], ["preview word", "at most 64"]),
    ("typeset-48k", "/typeset", lambda p: ["x" * 48000], ["type tester", "at most 2,000"]),
    ("random-text-48k", "/random_font", lambda p: [1, 1.0, False, 2, "x" * 48000], ["type tester", "at most 2,000"]),
    ("svg-text-48k", "/fewshot_svg", lambda p: [_svgs(p["nine"][:2]), "", *_settings("x" * 48000)],
     ["at most 2,000"]),
    ("search-48k", "/search", lambda p: ["x" * 48000], ["search", "at most 100"]),
    ("name-48k", "/interp_preview", lambda p: ["x" * 48000, B, 0.5, ""], ["font name", "at most 200"]),
    ("letters-48k", "/fewshot_svg", lambda p: [_svgs(p["nine"][:2]), "A" * 48000, *_settings()], ["at most 64"]),
    ("switch-text-48k", "/use_candidate", lambda p: ["g", None, "x" * 48000], ["at most 2,000"]),
    # numbers: out of range, fractions, the wrong kind
    ("seed-negative", "/random_font", lambda p: [-1, 1.0, False, 2, ""], ["minimum"]),
    ("seed-huge", "/random_font", lambda p: [1e300, 1.0, False, 2, ""], ["maximum"]),
    ("seed-fraction", "/random_font", lambda p: [1.5, 1.0, False, 2, ""], ["seed", "whole number"]),
    ("seed-text", "/random_font", lambda p: ["nan", 1.0, False, 2, ""], ["seed", "give a number"]),
    ("temperature-zero", "/random_font", lambda p: [1, 0.0, False, 2, ""], ["minimum"]),
    ("temperature-negative", "/random_font", lambda p: [1, -1.0, False, 2, ""], ["minimum"]),
    ("samples-zero", "/random_font", lambda p: [1, 1.0, False, 0, ""], ["minimum"]),
    ("samples-huge", "/random_font", lambda p: [1, 1.0, False, 10**6, ""], ["maximum"]),
    ("samples-fraction", "/random_font", lambda p: [1, 1.0, False, 2.5, ""], ["candidates", "whole number"]),
    ("lambda-negative", "/interp_preview", lambda p: [A, B, -0.5, ""], ["minimum"]),
    ("lambda-big", "/interpolate", lambda p: [A, B, 7.0, *_settings()], ["maximum"]),
    ("lambda-nothing", "/interp_preview", lambda p: [A, B, None, ""], ["λ", "give a number"]),
    ("nan-from-the-client", "/random_font", lambda p: [float("nan"), 1.0, False, 2, ""], ["json"]),
    ("inf-from-the-client", "/interp_preview", lambda p: [A, B, float("inf"), ""], ["json"]),
    # the font's name and the licence switch: the command line's --family check, the switch's two values
    ("family-not-a-family", "/random_font", lambda p: [1, 1.0, False, 2, "", "My/Font"],
     ["the font name", "only letters, digits and spaces"]),
    ("family-too-long", "/random_font", lambda p: [1, 1.0, False, 2, "", "x" * 40], ["the font name", "at most 31"]),
    ("family-48k", "/interpolate", lambda p: [A, B, 0.5, *_settings(), "x" * 48000], ["font name", "at most 64"]),
    ("family-not-text", "/reconstruct", lambda p: [A, *_settings(), ["My Sans"]], ["font name"]),
    ("licences-other", "/random_font", lambda p: [1, 1.0, False, 2, "", "", "gpl"], ["not one of its 2"]),
    ("licences-path", "/fewshot_example", lambda p: ["Gamaliel", ["A"], *_few(), "", "/etc/passwd"],
     ["not one of its"]),
    # uploads
    ("font-text-renamed", "/fewshot_font", lambda p: [handle_file(p["text"]), ["A"], *_settings()],
     ["text.ttf", "not a font file"]),
    ("font-truncated", "/fewshot_font", lambda p: [handle_file(p["truncated"]), ["A"], *_settings()],
     ["truncated.ttf", "damaged"]),
    ("font-empty", "/fewshot_font", lambda p: [handle_file(p["empty"]), ["A"], *_settings()], ["0 bytes"]),
    ("font-sparse-200mb", "/fewshot_font", lambda p: [handle_file(p["sparse"]), ["A"], *_settings()],
     ["maximum file size"]),
    ("font-none", "/fewshot_font", lambda p: [None, ["A"], *_settings()], ["upload a font file"]),
    ("regenerate-not-a-flag", "/fewshot_font",
     lambda p: [handle_file("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"), ["A"], *_settings(), "yes"],
     ["checkbox"]),
    # booleans: true or false, nothing else (Python would read "nan", [] or None as one)
    ("refine-text", "/random_font", lambda p: [1, 1.0, "nan", 2, ""], ["the refine checkbox", "true or false", "nan"]),
    ("refine-list", "/interpolate", lambda p: [A, B, 0.5, [], 0, 2, ""], ["the refine checkbox", "true or false"]),
    ("refine-nothing", "/reconstruct", lambda p: [A, None, 0, 2, ""], ["the refine checkbox", "not nothing"]),
    ("refine-number", "/fewshot_example", lambda p: ["Gamaliel", ["A"], 1, 0, 2, ""], ["the refine checkbox"]),
    ("regenerate-nothing", "/fewshot_example", lambda p: ["Gamaliel", ["A"], *_settings(), None],
     ["the regenerate checkbox", "not nothing"]),
    ("regenerate-list", "/fewshot_svg", lambda p: [_svgs(p["nine"][:2]), "", *_settings(), ["yes"]],
     ["the regenerate checkbox"]),
    ("font-nothing-ticked", "/fewshot_font", lambda p: [handle_file(p["text"]), None, *_settings()],
     ["tick 1 to 8"]),
    ("svg-billion-laughs", "/fewshot_svg", lambda p: [_svgs([p["laughs"]]), "", *_settings()], ["entit"]),
    ("svg-external-entity", "/fewshot_svg", lambda p: [_svgs([p["external"]]), "", *_settings()],
     ["external entity"]),
    ("svg-not-svg", "/fewshot_svg", lambda p: [_svgs([p["plain"]]), "", *_settings()], ["a_.svg"]),
    ("svg-non-letter-name", "/fewshot_svg", lambda p: [_svgs([p["star"]]), "", *_settings()],
     ["star.svg", "which letter"]),
    ("svg-too-many", "/fewshot_svg", lambda p: [_svgs(p["nine"]), "", *_settings()], ["at most 8"]),
    ("svg-none", "/fewshot_svg", lambda p: [[], "", *_settings()], ["upload 1 to 8"]),
    ("svg-wrong-type", "/fewshot_svg", lambda p: [_svgs([p["text"]]), "", *_settings()], ["invalid file type"]),
    # the placement's hand correction: the sliders' ranges, then the library's own check
    ("svg-scale-huge", "/fewshot_svg", lambda p: [_svgs(p["nine"][:2]), "", *_few(), 50.0, 0.0], ["maximum"]),
    ("svg-shift-text", "/fewshot_svg", lambda p: [_svgs(p["nine"][:2]), "", *_few(), 1.0, "up"],
     ["move up", "give a number"]),
    ("placement-scale-zero", "/svg_placement", lambda p: [_svgs(p["nine"][:2]), "", 0.0, 0.0], ["minimum"]),
    ("placement-laughs", "/svg_placement", lambda p: [_svgs([p["laughs"]]), "", 1.0, 0.0], ["entit"]),
    # empty inputs
    ("preview-empty-names", "/interp_preview", lambda p: ["", "", 0.5, ""], ["choose a font"]),
    ("strip-nothing", "/interp_strip", lambda p: [None, None, None], ["choose a font"]),
    ("reconstruct-empty", "/reconstruct", lambda p: ["", *_settings()], ["choose a font"]),
    ("switch-nothing", "/use_candidate", lambda p: [None, None, None], ["generate a font first"]),
    ("search-empty", "/search", lambda p: [""], None),
    ("typeset-empty", "/typeset", lambda p: [None], None),
    ("random-all-empty", "/random_font", lambda p: [None, None, None, None, None], ["give a number"]),
]


def _shown(api: str, out) -> str:
    """What the person reads of a reply: the status line, or the preview's text."""
    if isinstance(out, (list, tuple)):
        return str(out[2])  # generating endpoints: (grid, info, status, …); search: (map, font, status)
    if isinstance(out, dict):
        return json.dumps(out)
    return html.unescape(str(out))


def _outcome(client, api, args) -> tuple[str, str]:
    """("ok" | "refused", the message or reply) within TIMEOUT_S (a hang fails the case)."""
    job = client.submit(*args, api_name=api)
    try:
        out = job.result(timeout=TIMEOUT_S)
    except (gradio_client.exceptions.AppError, ValueError) as e:  # gr.Error, or the client's own check
        return "refused", str(e)
    text = _shown(api, out)
    return ("refused" if "⚠️" in text else "ok"), text


@pytest.mark.parametrize("name,api,inputs,expect", CASES, ids=[c[0] for c in CASES])
def test_each_bad_input_is_refused_in_one_line(client, files, name, api, inputs, expect):
    kind, text = _outcome(client, api, inputs(files))
    if expect is None:
        assert kind == "ok", (name, text[:300])
        return
    assert kind == "refused", (name, text[:300])
    message = text[text.find("⚠️"):] if "⚠️" in text else text
    message = message.split("</div>")[0].strip()
    assert "\n" not in message and len(message) < 400, (name, message)
    assert "traceback" not in message.lower(), (name, message)
    for word in expect:
        assert word.lower() in message.lower(), (name, word, message)
    for secret in SECRETS:
        assert secret not in text, (name, secret, text[:300])


def _raw(url: str, api: str, body: str) -> tuple[str, str]:
    """A call in JSON that gradio_client will not write (NaN, Infinity, a server path as a
    file): → (last event, its data), within TIMEOUT_S."""
    r = httpx.post(f"{url}gradio_api/call/{api}", content=body, headers={"content-type": "application/json"},
                   timeout=TIMEOUT_S)
    if r.status_code != 200:
        return f"http {r.status_code}", r.text
    event, data = "", ""
    with httpx.stream("GET", f"{url}gradio_api/call/{api}/{r.json()['event_id']}", timeout=TIMEOUT_S) as s:
        for line in s.iter_lines():
            if line.startswith("event:"):
                event = line[6:].strip()
            elif line.startswith("data:"):
                data = line[5:].strip()
    return event, data


def _file(path):
    return {"path": path, "orig_name": "font.ttf", "meta": {"_type": "gradio.FileData"}}


RAW = [
    ("seed-nan", "random_font", '{"data": [NaN, 1.0, false, 2, "", "", "ofl"]}', ["seed", "finite"]),
    ("samples-nan", "random_font", '{"data": [1, 1.0, false, NaN, "", "", "ofl"]}', ["candidates", "finite"]),
    ("temperature-inf", "random_font", '{"data": [1, Infinity, false, 2, "", "", "ofl"]}', ["maximum"]),
    ("lambda-nan", "interp_preview", f'{{"data": ["{A}", "{B}", NaN, "", null, "ofl"]}}', ["λ", "finite"]),
    ("lambda-minus-inf", "interp_preview", f'{{"data": ["{A}", "{B}", -Infinity, "", null, "ofl"]}}', ["minimum"]),
    ("server-path-shadow", "fewshot_font", json.dumps({"data": [_file("/etc/shadow"), ["A"], *_few(), *NAMING]}),
     ["cannot"]),
    ("server-path-font", "fewshot_font",
     json.dumps({"data": [_file("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"), ["A"], *_few(), *NAMING]}),
     ["cannot"]),
    ("server-path-fifo", "fewshot_font", json.dumps({"data": [_file("FIFO"), ["A"], *_few(), *NAMING]}), ["cannot"]),
    ("server-path-svg", "fewshot_svg", json.dumps({"data": [[_file("/etc/passwd")], "", *_few(), 1.0, 0.0, *NAMING]}),
     ["cannot"]),
    ("server-path-placement", "svg_placement", json.dumps({"data": [[_file("/etc/passwd")], "", 1.0, 0.0]}),
     ["cannot"]),
]


def _raw_text(event: str, data: str) -> str:
    """The message of an error event, or the reply's status / preview."""
    parsed = json.loads(data) if data else None
    if not isinstance(parsed, list):
        return str(parsed or "")
    shown = [html.unescape(x) for x in parsed if isinstance(x, str)]
    return next((x for x in shown if "⚠️" in x), " ".join(shown))


@pytest.mark.parametrize("name,api,body,expect", RAW, ids=[c[0] for c in RAW])
def test_raw_json_the_client_would_not_send(studio, files, name, api, body, expect):
    event, data = _raw(studio[0], api, body.replace("FIFO", files["fifo"]))
    assert event in ("complete", "error"), (name, event, data[:300])
    text = _raw_text(event, data)
    if event == "complete":
        assert "⚠️" in text, (name, text[:300])
    assert "traceback" not in text.lower() and "root:" not in text, (name, text[:300])
    for word in expect:
        assert word.lower() in text.lower(), (name, word, text[:300])


@pytest.mark.parametrize("route", ["/etc/passwd", "../../../../etc/passwd", "%2e%2e/%2e%2e/%2e%2e/etc/passwd",
                                   "WORK/../../../../etc/passwd", "WORK/../../../../etc/shadow"])
def test_file_routes_refuse_traversal(studio, route):
    url, demo = studio
    route = route.replace("WORK", demo.dvf["downloads"].work)
    try:
        with urllib.request.urlopen(f"{url}gradio_api/file={route}", timeout=30) as r:
            body = r.read()
            status = r.status
    except urllib.error.HTTPError as e:
        body, status = e.read(), e.code
    assert status in (400, 403, 404), (route, status)
    assert b"root:" not in body


def test_still_serving_after_the_corpus(studio, client):
    """One good request of each kind after every bad one: all answered."""
    out = client.submit(5, 1.0, False, 2, "Ab", api_name="/random_font").result(timeout=TIMEOUT_S)
    assert out[2].startswith("Generated"), out[2]
    assert client.predict("Ab", api_name="/typeset").count("<path") == 2
    preview = client.submit(A, B, 0.25, "Ab", api_name="/interp_preview").result(timeout=TIMEOUT_S)
    assert 'data-t="0.250"' in preview
    name = "★ " + json.loads(out[5])["generated"][-1]["name"]
    own = client.submit(name, B, "", api_name="/interp_strip").result(timeout=TIMEOUT_S)
    assert own.count("λ=") == 7
