"""scripts/fetch_fontsource.py without network: real npm-style tarballs built here, one taken
from the cache, one delivered by a pack command (a shell script standing in for npm), one
whose pack command fails, one with no latin subset, one corrupt."""
from __future__ import annotations

import io
import json
import os
import stat
import subprocess
import sys
import tarfile
from pathlib import Path

import pytest
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from fontTools.ttLib import TTFont

pytest.importorskip("brotli")

ROOT = Path(__file__).resolve().parent.parent
SCRIPT = ROOT / "scripts" / "fetch_fontsource.py"
GLYPHS = [".notdef", "A", "B", "C"]


def build_font(flavor: str | None) -> bytes:
    """A minimal real TrueType font with a few box-ish glyphs."""
    fb = FontBuilder(1000, isTTF=True)
    fb.setupGlyphOrder(GLYPHS)
    fb.setupCharacterMap({ord(c): c for c in "ABC"})
    glyphs = {}
    for i, g in enumerate(GLYPHS):
        pen = TTGlyphPen(None)
        w = 100 + 50 * i
        pen.moveTo((50, 0))
        pen.lineTo((50, 700))
        pen.lineTo((50 + w, 700))
        pen.lineTo((50 + w, 0))
        pen.closePath()
        glyphs[g] = pen.glyph()
    fb.setupGlyf(glyphs)
    fb.setupHorizontalMetrics({g: (600, 50) for g in GLYPHS})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    fb.setupNameTable({"familyName": "Test Sans", "styleName": "Regular"})
    fb.setupOS2()
    fb.setupPost()
    font = fb.font
    font.flavor = flavor
    buf = io.BytesIO()
    font.save(buf)
    return buf.getvalue()


def add(tf: tarfile.TarFile, name: str, data: bytes) -> None:
    ti = tarfile.TarInfo(name)
    ti.size = len(data)
    ti.mode = 0o644
    tf.addfile(ti, io.BytesIO(data))


def make_tarball(path: Path, name: str, version: str = "5.0.0", latin: bool = True) -> None:
    woff2 = build_font("woff2")
    woff = build_font("woff")
    with tarfile.open(path, "w:gz") as tf:
        pkg = {"name": f"@fontsource/{name}", "version": version, "license": "OFL-1.1",
               "description": f"Self-host the {name.title()} font in a neatly bundled NPM package."}
        add(tf, "package/package.json", json.dumps(pkg).encode())
        add(tf, "package/LICENSE", b"SIL Open Font License 1.1 (test)\n")
        add(tf, "package/index.css", b"/* css */\n")
        if latin:
            add(tf, f"package/files/{name}-latin-400-normal.woff2", woff2)
            add(tf, f"package/files/{name}-latin-400-normal.woff", woff)   # woff2 wins
            add(tf, f"package/files/{name}-latin-700-italic.woff", woff)   # only a woff
        add(tf, f"package/files/{name}-latin-ext-400-normal.woff2", woff2)
        add(tf, f"package/files/{name}-cyrillic-400-normal.woff2", woff2)
        add(tf, f"package/files/{name}-latin-wght-normal.woff2", woff2)
        add(tf, f"package/files/{name}-latin-standard-normal.woff2", woff2)
        add(tf, "../evil.txt", b"evil\n")
        add(tf, "/tmp/abs-evil.txt", b"evil\n")
        link = tarfile.TarInfo(f"package/files/{name}-latin-300-normal.woff2")
        link.type = tarfile.SYMTYPE
        link.linkname = "/etc/passwd"
        tf.addfile(link)


@pytest.fixture
def world(tmp_path: Path):
    cache = tmp_path / "cache"
    cache.mkdir()
    stock = tmp_path / "stock"            # what the fake registry "serves"
    stock.mkdir()
    make_tarball(cache / "fontsource-cachedfont-5.0.0.tgz", "cachedfont")
    make_tarball(stock / "fontsource-packedfont-5.1.2.tgz", "packedfont", "5.1.2")
    make_tarball(cache / "fontsource-nolatin-5.0.0.tgz", "nolatin", latin=False)
    log = tmp_path / "pack.log"
    pack = tmp_path / "fakepack.sh"
    # called as: fakepack.sh pack @fontsource/NAME --pack-destination DIR --silent
    pack.write_text(f"""#!/bin/sh
echo "$2" >> "{log}"
name="${{2#@fontsource/}}"
for f in "{stock}"/fontsource-"$name"-*.tgz; do
  [ -f "$f" ] || {{ echo "404 $2" >&2; exit 1; }}
  cp "$f" "$4/"
done
""")
    pack.chmod(pack.stat().st_mode | stat.S_IXUSR)
    lst = tmp_path / "list.txt"
    lst.write_text("# test corpus\n@fontsource/cachedfont\n@fontsource/packedfont\n"
                   "@fontsource/missingfont\n@fontsource/nolatin\n\n@fontsource/../bad\n")
    return {"tmp": tmp_path, "cache": cache, "stock": stock, "log": log, "pack": pack,
            "list": lst, "out": tmp_path / "out"}


def run(w, lst=None):
    cmd = [sys.executable, str(SCRIPT), "--out", str(w["out"]), "--cache", str(w["cache"]),
           "--list", str(lst or w["list"]), "--jobs", "3", "--pack-command", str(w["pack"]),
           "--timeout", "30"]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120, cwd=w["tmp"])


def log_lines(w) -> list[str]:
    return w["log"].read_text().splitlines() if w["log"].exists() else []


def test_fetch(world):
    w = world
    abs_before = Path("/tmp/abs-evil.txt").exists()
    r = run(w)
    assert r.returncode == 0, r.stderr + r.stdout
    out = w["out"]

    # the cached one: only the latin static fonts, woff2 preferred, woff only where alone
    for name in ("cachedfont", "packedfont"):
        d = out / name
        got = sorted(p.name for p in d.iterdir())
        assert got == ["LICENSE", f"{name}-latin-400-normal.woff2",
                       f"{name}-latin-700-italic.woff", "source.json"], got
        font = TTFont(d / f"{name}-latin-400-normal.woff2")
        assert font.flavor == "woff2"
        assert font.getGlyphOrder() == GLYPHS
        assert font.getBestCmap()[ord("B")] == "B"
        assert len(font["glyf"]["C"].getCoordinates(font["glyf"])[0]) == 4
        assert TTFont(d / f"{name}-latin-700-italic.woff").flavor == "woff"
        src = json.loads((d / "source.json").read_text())
        assert src["package"] == f"@fontsource/{name}"
        assert src["license"] == "OFL-1.1"
        assert src["family"] == name.title()
        assert src["files"] == [f"{name}-latin-400-normal.woff2", f"{name}-latin-700-italic.woff"]
        assert (d / "LICENSE").read_text().startswith("SIL Open Font License")
    assert json.loads((out / "packedfont" / "source.json").read_text())["version"] == "5.1.2"
    # the packed tarball landed in the cache under npm's name
    assert (w["cache"] / "fontsource-packedfont-5.1.2.tgz").is_file()
    assert not list(w["cache"].glob(".pack-*"))

    # nothing escaped: no evil member anywhere, no symlink followed
    assert not list(w["tmp"].rglob("evil.txt")) and not (w["tmp"].parent / "evil.txt").exists()
    assert Path("/tmp/abs-evil.txt").exists() == abs_before
    assert not any(p.is_symlink() for p in out.rglob("*"))

    # the pack command ran only for the two packages not in the cache (missing: twice, retry)
    calls = log_lines(w)
    assert sorted(set(calls)) == ["@fontsource/missingfont", "@fontsource/packedfont"]
    assert calls.count("@fontsource/missingfont") == 2
    assert calls.count("@fontsource/packedfont") == 1

    rep = json.loads((out / "fetch-report.json").read_text())
    assert rep["packages"] == 5 and rep["fetched"] == 2 and rep["from_cache"] == 1
    assert rep["font_files"] == 4
    assert rep["dropped"] == {"npm-error": 1, "no-latin": 1, "bad-name": 1}
    by = {x["package"]: x for x in rep["results"]}
    assert by["@fontsource/missingfont"]["status"] == "dropped"
    assert by["@fontsource/missingfont"]["reason"] == "npm-error"
    assert "404" in by["@fontsource/missingfont"]["detail"]
    assert by["@fontsource/nolatin"]["reason"] == "no-latin"
    assert by["@fontsource/cachedfont"]["from_cache"] is True
    assert by["@fontsource/packedfont"]["from_cache"] is False
    assert by["@fontsource/cachedfont"]["unsafe_members_skipped"] == 3
    assert not (out / "nolatin").exists() and not (out / "missingfont").exists()
    assert r.stdout.strip().splitlines()[-1] == (
        "fontsource: 5 packages: 2 fetched (1 from cache), 4 font files; "
        "dropped 3 (npm-error 1, no-latin 1, bad-name 1)")

    # second run, the packages that exist: all from the cache, the pack command never runs
    before = log_lines(w)
    lst2 = w["tmp"] / "list2.txt"
    lst2.write_text("@fontsource/cachedfont\n@fontsource/packedfont\n@fontsource/nolatin\n")
    r2 = run(w, lst2)
    assert r2.returncode == 0, r2.stderr + r2.stdout
    assert log_lines(w) == before
    rep2 = json.loads((out / "fetch-report.json").read_text())
    assert rep2["fetched"] == 2 and rep2["from_cache"] == 2 and rep2["font_files"] == 4
    assert TTFont(out / "packedfont" / "packedfont-latin-400-normal.woff2").getGlyphOrder() == GLYPHS


def test_corrupt_cached_tarball_is_refetched(world):
    w = world
    (w["cache"] / "fontsource-packedfont-5.1.2.tgz").write_bytes(b"\x1f\x8b not a tarball")
    lst = w["tmp"] / "one.txt"
    lst.write_text("@fontsource/packedfont\n")
    r = run(w, lst)
    assert r.returncode == 0, r.stderr + r.stdout
    assert log_lines(w) == ["@fontsource/packedfont"]
    rep = json.loads((w["out"] / "fetch-report.json").read_text())
    assert rep["fetched"] == 1 and rep["from_cache"] == 0


def test_nothing_fetched_exits_nonzero(world):
    w = world
    lst = w["tmp"] / "none.txt"
    lst.write_text("@fontsource/missingfont\n@fontsource/nolatin\n")
    r = run(w, lst)
    assert r.returncode == 1
    assert "no package fetched" in r.stderr
    rep = json.loads((w["out"] / "fetch-report.json").read_text())
    assert rep["fetched"] == 0 and rep["dropped"] == {"npm-error": 1, "no-latin": 1}
