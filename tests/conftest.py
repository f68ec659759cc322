"""Real, small inputs for the tests: the DejaVu fonts every machine has, and OpenType/CFF
fonts built here with fontTools' FontBuilder from DejaVu's own outlines."""
from __future__ import annotations

import contextlib
import glob
import os
import shutil
import tempfile
import time

import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.t2CharStringPen import T2CharStringPen
from fontTools.pens.transformPen import TransformPen
from fontTools.ttLib import TTFont

from model.outline.glyph import CHARS

DEJAVU_DIRS = ["/usr/share/fonts/truetype/dejavu", "/usr/share/fonts/dejavu",
               "/usr/local/share/fonts"]


CHROMIUM = os.environ.get("CHROMIUM", "/usr/bin/chromium")


@contextlib.contextmanager
def served(*args, **kwargs):
    """The studio launched on a free local port (``app.__main__.launch``'s arguments) → (demo,
    url); closed after, and torch's thread count given back."""
    import torch

    from app.__main__ import launch
    from app.chromium import free_port

    threads = torch.get_num_threads()
    demo, url = launch(*args, port=free_port(), block=False, **kwargs)
    try:
        yield demo, url
    finally:
        demo.close()
        torch.set_num_threads(threads)


@contextlib.contextmanager
def chromium_page(url: str, **context):
    """A page of Debian's Chromium (headless, Playwright) on ``url``, its map drawn."""
    if not os.path.exists(CHROMIUM):
        pytest.fail(f"no Chromium at {CHROMIUM}: run scripts/install-system.sh (installs Debian's chromium)")
    sync_api = pytest.importorskip("playwright.sync_api")
    from app.chromium import FLAGS

    profile = tempfile.mkdtemp(prefix="dvf-chromium-")
    pw = sync_api.sync_playwright().start()
    try:
        ctx = pw.chromium.launch_persistent_context(profile, executable_path=CHROMIUM, args=FLAGS, headless=True,
                                                    viewport={"width": 1400, "height": 1000}, **context)
        page = ctx.new_page()
        page.set_default_timeout(90_000)
        page.goto(url)
        page.wait_for_selector("#style-map .scatterlayer .point")
        yield page
        ctx.close()
    finally:
        pw.stop()
        shutil.rmtree(profile, ignore_errors=True)


def wait_for(predicate, timeout: float, what: str = "condition"):
    """``predicate()``'s first truthy value within ``timeout`` seconds (polled every 0.2 s)."""
    end = time.time() + timeout
    while time.time() < end:
        value = predicate()
        if value:
            return value
        time.sleep(0.2)
    raise AssertionError(f"timed out waiting for {what}")


def drag_slider(page, elem_id: str, fractions):
    """Drag a Gradio slider's handle from its middle through ``fractions`` of its track."""
    slider = page.locator(f"#{elem_id} input[type=range]")
    slider.scroll_into_view_if_needed()
    box = slider.bounding_box()
    y = box["y"] + box["height"] / 2
    page.mouse.move(box["x"] + box["width"] * 0.5, y)
    page.mouse.down()
    for f in fractions:
        page.mouse.move(box["x"] + box["width"] * f, y, steps=3)
    page.mouse.up()


def find_font(name: str) -> str:
    for d in DEJAVU_DIRS:
        p = os.path.join(d, name)
        if os.path.exists(p):
            return p
    hits = glob.glob(f"/usr/share/fonts/**/{name}", recursive=True)
    if hits:
        return hits[0]
    pytest.fail(f"{name} not found: install fonts-dejavu-core")


@pytest.fixture(scope="session")
def dejavu_sans():
    return find_font("DejaVuSans.ttf")


@pytest.fixture(scope="session")
def dejavu_serif():
    return find_font("DejaVuSerif.ttf")
OFL_NOTICE = ("This Font Software is licensed under the SIL Open Font License, Version 1.1. This license is "
              "available with a FAQ at: https://openfontlicense.org")


def build_cff_font(path: str, source: str, chars: str = CHARS, empty: str = "",
                   family: str = "Test Cff", style: str = "Regular", slant: float = 0.0, licence: str = "") -> str:
    """An OpenType/CFF font whose letters are the source font's outlines (cubic, reversed
    to PostScript orientation by the CFF pen's conventions), optionally slanted; letters in
    ``empty`` get an empty outline, letters outside ``chars`` are left out; ``licence``: its
    name ID 13."""
    src = TTFont(source)
    gs = src.getGlyphSet()
    cmap = src.getBestCmap()
    upm = src["head"].unitsPerEm
    names = [".notdef", "space"] + [("u_" + c if c.isupper() else c) for c in chars]
    charstrings, metrics = {}, {}
    pen = T2CharStringPen(upm // 2, None)
    charstrings[".notdef"] = pen.getCharString()
    metrics[".notdef"] = (upm // 2, 0)
    pen = T2CharStringPen(upm // 3, None)
    charstrings["space"] = pen.getCharString()
    metrics["space"] = (upm // 3, 0)
    out_cmap = {32: "space"}
    for c, gname in zip(chars, names[2:]):
        src_name = cmap[ord(c)]
        adv, lsb = src["hmtx"][src_name]
        pen = T2CharStringPen(adv, gs)
        if c not in empty:
            gs[src_name].draw(TransformPen(pen, (1, 0, slant, 1, 0, 0)))
        charstrings[gname] = pen.getCharString()
        metrics[gname] = (adv, lsb)
        out_cmap[ord(c)] = gname
    return save_cff(path, upm, names, out_cmap, charstrings, metrics, family, style, licence=licence,
                    os2=dict(sTypoAscender=int(upm * 0.9), usWinAscent=int(upm * 0.9), usWinDescent=int(upm * 0.25)))


def save_cff(path: str, upm: int, names: list, cmap: dict, charstrings: dict, metrics: dict,
             family: str = "Test Cff", style: str = "Regular", os2: dict | None = None, licence: str = "") -> str:
    """An OpenType/CFF font of ready charstrings (glyph order ``names``, ``cmap`` code → name,
    ``metrics`` name → (advance, lsb)) written to ``path``."""
    fb = FontBuilder(upm, isTTF=False)
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap(cmap)
    fb.setupCFF(f"{family.replace(' ', '')}-{style}", {"FullName": f"{family} {style}"}, charstrings, {})
    fb.setupHorizontalMetrics(metrics)
    fb.setupHorizontalHeader(ascent=int(upm * 0.9), descent=-int(upm * 0.25))
    fb.setupNameTable({"familyName": family, "styleName": style, **({"licenseDescription": licence} if licence else {})})
    fb.setupOS2(**(os2 or {}))
    fb.setupPost()
    fb.save(path)
    return path


@pytest.fixture(scope="session")
def cff_font(tmp_path_factory, dejavu_sans):
    return build_cff_font(str(tmp_path_factory.mktemp("cff") / "TestCff-Regular.otf"), dejavu_sans)


def type1_font() -> str | None:
    """A Type 1 font if one is installed (CI installs fonts-urw-base35, part of the corpus)."""
    for pattern in ("/usr/share/fonts/X11/Type1/*.pfb", "/usr/share/fonts/type1/**/*.pfb",
                    "/usr/share/fonts/type1/**/*.t1", "/usr/share/fonts/**/*.pfa"):
        for hit in sorted(glob.glob(pattern, recursive=True)):
            if "NimbusRoman-Regular" in hit or "NimbusSans-Regular" in hit:
                return hit
    return None


@pytest.fixture
def font_folder(tmp_path, dejavu_sans, dejavu_serif):
    """A folder as the builder sees the corpus: two good TrueType fonts, a good CFF font, a
    duplicate of one of them under another name, and every kind of bad file."""
    d = tmp_path / "fonts"
    (d / "sub").mkdir(parents=True)
    shutil.copy(dejavu_sans, d / "DejaVuSans.ttf")
    shutil.copy(dejavu_serif, d / "sub" / "DejaVuSerif.ttf")
    shutil.copy(dejavu_sans, d / "sub" / "CopyOfSans.ttf")  # duplicate outlines
    build_cff_font(str(d / "Slanted-Regular.otf"), dejavu_sans, family="Slanted Test", slant=0.2)
    build_cff_font(str(d / "Missing-Regular.otf"), dejavu_sans, chars=CHARS[:40], family="Missing Test")
    build_cff_font(str(d / "Empty-Regular.otf"), dejavu_sans, empty="q", family="Empty Test")
    (d / "notes.ttf").write_text("this is a text file, not a font\n")
    data = open(dejavu_serif, "rb").read()
    (d / "Truncated.ttf").write_bytes(data[: len(data) // 3])
    return d


@pytest.fixture(scope="session")
def dejavu_dataset(tmp_path_factory, dejavu_sans):
    """A dataset built from the machine's DejaVu fonts (Bitstream Vera: outside the default licence
    policy) plus slanted CFF versions of them under the OFL (which may lend glyphs)."""
    from model.data.corpus import build

    root = tmp_path_factory.mktemp("dejavu_ds")
    fonts = root / "fonts"
    fonts.mkdir()
    srcs = sorted(glob.glob(os.path.join(os.path.dirname(dejavu_sans), "DejaVu*.ttf")))
    for s in srcs:
        shutil.copy(s, fonts / os.path.basename(s))
    for i, slant in enumerate((0.15, 0.3)):
        for s in srcs[:3]:
            build_cff_font(str(fonts / f"Slant{i}-{os.path.basename(s)[:-4]}.otf"), s,
                           family=f"Slant{i} {os.path.basename(s)[:-4]}", slant=slant, licence=OFL_NOTICE)
    out = root / "ds"
    build([str(fonts)], str(out), max_commands=50, workers=2, progress=False)
    return str(out)


@pytest.fixture(scope="session")
def tiny_checkpoint(tmp_path_factory, dejavu_dataset):
    """A tiny model trained here for a few dozen steps (rasterizer, main, SR), exported as
    the app ships it, with its style map: (checkpoint path, style map path)."""
    from model.data.style_map_build import compute
    from model.training.export import export
    from model.training.loop import train
    from model.training.options import TrainOptions

    root = tmp_path_factory.mktemp("tiny_ckpt")

    def args(run, steps, **kw):
        a = dict(data=dejavu_dataset, run=str(root / run), preset="tiny", config={"lr": 3e-3}, minutes=0,
                 steps=0, max_steps=steps, resume=False, device="cpu", ndr=None, seed=0, log_every=50,
                 val_every=1000, val_fonts=4, checkpoint_minutes=10.0)
        a.update(kw)
        return TrainOptions(**a)

    train("ndr", args("ndr", 40))
    train("main", args("main", 80, ndr=str(root / "ndr" / "last.pt")))
    train("sr", args("sr", 10))
    ckpt = str(root / "tiny.pt")
    export(str(root / "main" / "last.pt"), str(root / "sr" / "last.pt"), ckpt, half=True)
    smap = str(root / "style_map.npz")
    compute(ckpt, dejavu_dataset).save(smap)
    return ckpt, smap


@pytest.fixture(scope="session")
def tiny_nearest(tmp_path_factory, dejavu_dataset):
    """The nearest-font outline asset of the DejaVu dataset (matches tiny_checkpoint's map)."""
    from model.data.nearest import pack

    path = str(tmp_path_factory.mktemp("nearest") / "nearest_outlines.npz")
    pack(dejavu_dataset, path, progress=False)
    return path


def build_picture_font(path: str, family: str, points: list, advance: int = 800) -> str:
    """An OpenType/CFF font whose 52 letters are all the same closed polygon ``points``
    (font units): a font no reader can read, or a dingbat font's pictures."""
    names = [".notdef", "space"] + [f"pic{i}" for i in range(52)]
    fb = FontBuilder(1000, isTTF=False)
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap({32: "space", **{ord(c): f"pic{i}" for i, c in enumerate(CHARS)}})
    strings = {}
    for n in names:
        pen = T2CharStringPen(advance, None)
        if n.startswith("pic"):
            pen.moveTo(points[0])
            for p in points[1:]:
                pen.lineTo(p)
            pen.closePath()
        strings[n] = pen.getCharString()
    fb.setupCFF(f"{family}-Regular", {"FullName": family}, strings, {})
    fb.setupHorizontalMetrics({n: (advance, 50) for n in names})
    fb.setupHorizontalHeader(ascent=900, descent=-250)
    fb.setupNameTable({"familyName": family, "styleName": "Regular"})
    fb.setupOS2(sTypoAscender=900, usWinAscent=900, usWinDescent=250)
    fb.setupPost()
    fb.save(path)
    return path


@pytest.fixture(scope="session")
def tiny_letters_checkpoint(tmp_path_factory):
    """A checkpoint of the 52 letters only, as every one before the wider set (and the
    shipped one): the tiny networks with random weights (nothing trained: only which
    characters it draws matters), the tiny checkpoint's latent size, so that its style map
    loads with it. (The tiny checkpoint itself draws all 75 characters.)"""
    import torch

    from model.nets.deepvecfont import DeepVecFont, SuperResolution, make_config, save_checkpoint
    from model.outline.charset import LETTERS

    with torch.random.fork_rng():
        torch.manual_seed(0)
        cfg = make_config("tiny", chars=LETTERS)
        nets = {"main": DeepVecFont(cfg).eval(), "sr": SuperResolution(cfg).eval()}
    path = str(tmp_path_factory.mktemp("letters_ckpt") / "letters.pt")
    save_checkpoint(path, nets, cfg)
    return path


@pytest.fixture(autouse=True, scope="session")
def _cache_folder(tmp_path_factory):
    """The caches the tools keep in the user's cache folder (the identity tables' renderings of the
    training fonts, ``model.report.identity``) go to a folder of the test session's own."""
    patch = pytest.MonkeyPatch()
    patch.setenv("XDG_CACHE_HOME", str(tmp_path_factory.mktemp("cache")))
    yield
    patch.undo()
