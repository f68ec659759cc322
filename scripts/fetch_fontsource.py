#!/usr/bin/env python3
"""Fetch the Google Fonts part of the training corpus from the npm registry (Fontsource).

Contract
--------
What is fetched: exactly the packages named in the list file (default
``scripts/fontsource-packages.txt``, one ``@fontsource/NAME`` per line; blank lines and
``#`` comments are ignored). That list is the corpus definition: nothing else is fetched.

How: every package's tarball is fetched with
``<pack-command> pack @fontsource/NAME --pack-destination <tmp dir in CACHE> --silent``
(default pack command ``npm``; timeout per call, one retry), then moved into CACHE as
``fontsource-NAME-VERSION.tgz``. A package whose tarball is already in CACHE is not fetched
again (the highest cached version is used), so a second run needs no network.

What is kept: from each tarball (opened with ``tarfile``, never ``extractall``; only regular
members with a relative path free of ``..`` and at most ``--max-member-mb`` in size are read)
only the static ``latin`` subset fonts ``package/files/NAME-latin-WEIGHT-STYLE.woff2`` with
WEIGHT in 100..900 and STYLE ``normal``/``italic``. A ``.woff`` is taken only for a
weight/style that has no ``.woff2``. Other subsets (latin-ext, cyrillic, numbered CJK
slices, ...), variable fonts (``-wght-``, ``-standard-``, ``-full-``, other axes) and all
other members are skipped.

Where it lands::

    OUT/NAME/NAME-latin-400-normal.woff2 ...   the font files
    OUT/NAME/LICENSE                          the package's LICENSE, if it has one
    OUT/NAME/source.json                      {"package", "version", "license", "family",
                                               "files", ...}
    OUT/fetch-report.json                     per-package status ("fetched"/"dropped"),
                                               reason for each drop, totals

Drop reasons: ``bad-name`` (list line is not ``@fontsource/NAME``), ``npm-error``,
``npm-timeout``, ``corrupt-tarball``, ``no-latin`` (no latin static font in the tarball),
``write-error``.

Resume: every output file (tarballs included) is written to a temporary name and moved into
place with ``os.replace``, so killing the script never leaves a half-written file, and
rerunning it continues from what is cached.

Exit status: 0 when at least one package was fetched; otherwise 1 with a one-line message
(2 for an unusable list file).
"""
from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import re
import shlex
import shutil
import subprocess
import sys
import tarfile
import tempfile
import threading
import time
import zlib
from collections import Counter
from pathlib import Path

HERE = Path(__file__).resolve().parent
DEFAULT_LIST = HERE / "fontsource-packages.txt"
SCOPE = "@fontsource/"
NAME_RE = re.compile(r"^[a-z0-9][a-z0-9-]*$")
SEMVER = r"\d+\.\d+\.\d+(?:-[0-9A-Za-z.-]+)?"
# NAME-latin-400-normal.woff2: the subset must be exactly "latin" and the weight a static
# one, so latin-ext-*, latin-wght-*, latin-standard-* etc. never match.
FONT_RE = re.compile(r"^(?P<id>[a-z0-9][a-z0-9-]*)-latin-(?P<weight>[1-9]00)-"
                     r"(?P<style>normal|italic)\.(?P<ext>woff2|woff)$")
LICENSE_NAMES = ("LICENSE", "LICENSE.txt", "LICENSE.md", "OFL.txt", "LICENCE")
META_CAP = 1 << 20          # package.json / metadata.json / LICENSE read cap (1 MB)
PROGRESS_EVERY = 10


class Dropped(Exception):
    def __init__(self, reason: str, detail: str = ""):
        super().__init__(f"{reason}: {detail}")
        self.reason = reason
        self.detail = detail


# ---------------------------------------------------------------- small helpers

def atomic_write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


def atomic_json(path: Path, obj) -> None:
    atomic_write(path, (json.dumps(obj, indent=2, ensure_ascii=False) + "\n").encode())


def version_key(v: str):
    main, _, pre = v.partition("-")
    nums = tuple(int(x) for x in main.split("."))
    return nums, pre == "", pre   # a release sorts above its pre-releases


def read_list(path: Path) -> list[str]:
    """The list's lines, stripped, comments and blanks dropped, duplicates removed."""
    seen, out = set(), []
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        if line and line not in seen:
            seen.add(line)
            out.append(line)
    return out


# ---------------------------------------------------------------- the tarball

def cached_tarball(cache: Path, name: str) -> Path | None:
    """The highest-versioned fontsource-NAME-VERSION.tgz in cache, or None."""
    pat = re.compile(rf"^fontsource-{re.escape(name)}-(?P<v>{SEMVER})\.tgz$")
    best = None
    try:
        entries = list(cache.iterdir())
    except FileNotFoundError:
        return None
    for p in entries:
        m = pat.match(p.name)
        if m and p.is_file():
            k = version_key(m.group("v"))
            if best is None or k > best[0]:
                best = (k, p)
    return best[1] if best else None


def npm_pack(name: str, cache: Path, pack_cmd: list[str], timeout: float,
             retries: int = 1) -> Path:
    """Fetch @fontsource/NAME's tarball into cache; return its path."""
    spec = SCOPE + name
    last = Dropped("npm-error", "not run")
    for attempt in range(retries + 1):
        if attempt:
            time.sleep(2)
        tmp = Path(tempfile.mkdtemp(prefix=f".pack-{name}-", dir=cache))
        try:
            try:
                r = subprocess.run(
                    [*pack_cmd, "pack", spec, "--pack-destination", str(tmp), "--silent"],
                    cwd=tmp, stdin=subprocess.DEVNULL, capture_output=True, text=True,
                    timeout=timeout)
            except subprocess.TimeoutExpired:
                last = Dropped("npm-timeout", f"no answer in {timeout:g} s")
                continue
            except OSError as e:
                last = Dropped("npm-error", f"cannot run {pack_cmd[0]}: {e}")
                continue
            tgz = sorted(tmp.glob("*.tgz"))
            if r.returncode != 0 or not tgz:
                msg = (r.stderr or r.stdout or "").strip().splitlines()
                msg = msg[-1] if msg else ""
                last = Dropped("npm-error", f"exit {r.returncode}"
                               + ("" if tgz else ", no tarball") + (f": {msg}" if msg else ""))
                continue
            src = tgz[0]
            m = re.match(rf"^fontsource-{re.escape(name)}-({SEMVER})\.tgz$", src.name)
            dest = cache / (src.name if m else f"fontsource-{name}-0.0.0.tgz")
            os.replace(src, dest)        # same file system: atomic
            return dest
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    raise last


def safe_member(m: tarfile.TarInfo, cap: int) -> bool:
    """A regular file with a relative path free of '..' and at most cap bytes."""
    if not m.isreg() or m.size > cap:
        return False
    n = m.name
    if n.startswith(("/", "\\")) or re.match(r"^[A-Za-z]:", n):
        return False
    parts = n.replace("\\", "/").split("/")
    return ".." not in parts


def read_tarball(path: Path, name: str, cap: int):
    """Read what we keep from the tarball: (package.json, metadata.json, license bytes,
    {filename: bytes} of the chosen latin fonts, count of unsafe members skipped)."""
    pkg, meta, lic = {}, {}, None
    fonts: dict[tuple[str, str], dict[str, tuple[str, tarfile.TarInfo]]] = {}
    unsafe = 0
    try:
        with tarfile.open(path, "r:*") as tf:
            members = tf.getmembers()
            by_name = {}
            for m in members:
                if not safe_member(m, cap):
                    unsafe += 1
                    continue
                by_name[m.name] = m
            # npm tarballs root everything at "package/" (a few old ones used another dir)
            roots = {n.split("/", 1)[0] for n in by_name if "/" in n}
            root = "package" if "package" in roots or not roots else sorted(roots)[0]

            def read(m: tarfile.TarInfo, limit: int | None = None) -> bytes | None:
                if limit is not None and m.size > limit:
                    return None
                f = tf.extractfile(m)
                return f.read() if f else None

            def read_json(rel: str) -> dict:
                m = by_name.get(f"{root}/{rel}")
                if m is None:
                    return {}
                raw = read(m, META_CAP)
                try:
                    obj = json.loads(raw) if raw else {}
                except (ValueError, UnicodeDecodeError):
                    return {}
                return obj if isinstance(obj, dict) else {}

            pkg = read_json("package.json")
            meta = read_json("metadata.json")
            ids = {name, str(meta.get("id", name))}
            for ln in LICENSE_NAMES:
                m = by_name.get(f"{root}/{ln}")
                if m is not None:
                    lic = read(m, META_CAP)
                    break
            for n, m in by_name.items():
                d, _, base = n.rpartition("/")
                if d != f"{root}/files":
                    continue
                fm = FONT_RE.match(base)
                if not fm or fm.group("id") not in ids:
                    continue
                key = (fm.group("weight"), fm.group("style"))
                fonts.setdefault(key, {})[fm.group("ext")] = (base, m)
            chosen = {}
            for key in sorted(fonts):
                base, m = fonts[key].get("woff2") or fonts[key]["woff"]
                data = read(m)
                if data is None:
                    continue
                chosen[base] = data
    except (tarfile.TarError, EOFError, zlib.error, OSError, ValueError) as e:
        raise Dropped("corrupt-tarball", f"{path.name}: {type(e).__name__}: {e}") from e
    return pkg, meta, lic, chosen, unsafe


def family_of(name: str, pkg: dict, meta: dict) -> str:
    if isinstance(meta.get("family"), str) and meta["family"]:
        return meta["family"]
    desc = pkg.get("description")
    if isinstance(desc, str):
        m = re.search(r"Self-host the (.+?) font", desc)
        if m:
            return m.group(1)
    return name.replace("-", " ").title()


# ---------------------------------------------------------------- one package

def process(entry: str, out: Path, cache: Path, pack_cmd: list[str], timeout: float,
            cap: int) -> dict:
    rec: dict = {"package": entry, "status": "dropped"}
    if not entry.startswith(SCOPE) or not NAME_RE.match(entry[len(SCOPE):]):
        rec.update(reason="bad-name", detail="not @fontsource/NAME")
        return rec
    name = entry[len(SCOPE):]
    rec["name"] = name
    try:
        tgz = cached_tarball(cache, name)
        from_cache = tgz is not None
        if tgz is None:
            tgz = npm_pack(name, cache, pack_cmd, timeout)
        try:
            pkg, meta, lic, fonts, unsafe = read_tarball(tgz, name, cap)
        except Dropped:
            if not from_cache:
                raise
            # a damaged cached tarball: fetch it once more
            tgz.unlink(missing_ok=True)
            from_cache = False
            tgz = npm_pack(name, cache, pack_cmd, timeout)
            pkg, meta, lic, fonts, unsafe = read_tarball(tgz, name, cap)
        m = re.match(rf"^fontsource-{re.escape(name)}-({SEMVER})\.tgz$", tgz.name)
        version = pkg.get("version") or (m.group(1) if m else None)
        rec.update(version=version, from_cache=from_cache, tarball=tgz.name)
        if unsafe:
            rec["unsafe_members_skipped"] = unsafe
        if not fonts:
            raise Dropped("no-latin", "no static latin .woff2/.woff in package/files/")
        dest = out / name
        try:
            for base, data in fonts.items():
                atomic_write(dest / base, data)
            if lic is not None:
                atomic_write(dest / "LICENSE", lic)
            files = sorted(fonts)
            lic_meta = meta.get("license") if isinstance(meta.get("license"), dict) else {}
            source = {
                "package": entry,
                "version": version,
                "license": pkg.get("license") or lic_meta.get("type"),
                "family": family_of(name, pkg, meta),
                "files": files,
                "license_file": "LICENSE" if lic is not None else None,
                "attribution": lic_meta.get("attribution"),
                "category": meta.get("category"),
                "homepage": pkg.get("homepage"),
            }
            atomic_json(dest / "source.json", source)
            # a font left over from an older version of the package no longer belongs here
            for p in dest.iterdir():
                if p.suffix in (".woff", ".woff2") and p.name not in fonts:
                    p.unlink()
        except OSError as e:
            raise Dropped("write-error", str(e)) from e
        rec.update(status="fetched", license=source["license"], family=source["family"],
                   files=files)
    except Dropped as d:
        rec.update(reason=d.reason, detail=d.detail)
    return rec


# ---------------------------------------------------------------- main

def summary_line(recs: list[dict]) -> str:
    ok = [r for r in recs if r["status"] == "fetched"]
    bad = [r for r in recs if r["status"] != "fetched"]
    nfiles = sum(len(r["files"]) for r in ok)
    cached = sum(1 for r in ok if r.get("from_cache"))
    line = (f"fontsource: {len(recs):,} packages: {len(ok):,} fetched ({cached:,} from cache), "
            f"{nfiles:,} font files; dropped {len(bad):,}")
    if bad:
        c = Counter(r["reason"] for r in bad)
        line += " (" + ", ".join(f"{k} {v}" for k, v in c.most_common()) + ")"
    return line


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True, type=Path, help="output folder (OUT)")
    ap.add_argument("--list", type=Path, default=DEFAULT_LIST,
                    help=f"package list (default {DEFAULT_LIST})")
    ap.add_argument("--jobs", type=int, default=4, help="parallel npm packs (default 4)")
    ap.add_argument("--cache", type=Path, default=None,
                    help="tarball cache (default: OUT-cache, next to OUT)")
    ap.add_argument("--pack-command", default="npm",
                    help="command run as '<it> pack SPEC --pack-destination DIR --silent'")
    ap.add_argument("--timeout", type=float, default=120.0, help="seconds per pack call")
    ap.add_argument("--max-member-mb", type=float, default=20.0,
                    help="largest tarball member read (MB, default 20)")
    args = ap.parse_args(argv)

    out: Path = args.out
    cache: Path = args.cache or out.with_name(out.name + "-cache")
    pack_cmd = shlex.split(args.pack_command)
    if not pack_cmd:
        print("fontsource: --pack-command is empty", file=sys.stderr)
        return 2
    try:
        entries = read_list(args.list)
    except OSError as e:
        print(f"fontsource: cannot read list {args.list}: {e}", file=sys.stderr)
        return 2
    if not entries:
        print(f"fontsource: list {args.list} names no package", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    cache.mkdir(parents=True, exist_ok=True)
    for stale in cache.glob(".pack-*"):          # left by a killed run
        shutil.rmtree(stale, ignore_errors=True)
    cap = int(args.max_member_mb * (1 << 20))

    t0 = time.monotonic()
    recs: dict[str, dict] = {}
    bar = None
    if sys.stderr.isatty():
        try:
            from tqdm import tqdm
            bar = tqdm(total=len(entries), unit="pkg", desc="fontsource")
        except ImportError:
            bar = None
    lock = threading.Lock()
    with cf.ThreadPoolExecutor(max_workers=max(1, args.jobs)) as ex:
        futs = {ex.submit(process, e, out, cache, pack_cmd, args.timeout, cap): e
                for e in entries}
        for fut in cf.as_completed(futs):
            e = futs[fut]
            try:
                rec = fut.result()
            except Exception as exc:  # a bug, not a package problem: keep going, record it
                rec = {"package": e, "status": "dropped", "reason": "internal-error",
                       "detail": f"{type(exc).__name__}: {exc}"}
            with lock:
                recs[e] = rec
                n = len(recs)
            if rec["status"] != "fetched":
                msg = f"fontsource: dropped {e}: {rec['reason']}: {rec.get('detail', '')}"
                (bar.write(msg) if bar else print(msg, flush=True))
            if bar:
                bar.update(1)
            elif n % PROGRESS_EVERY == 0 or n == len(entries):
                ok = sum(1 for r in recs.values() if r["status"] == "fetched")
                print(f"fontsource: {n}/{len(entries)} done ({ok} fetched) in "
                      f"{time.monotonic() - t0:.0f} s", flush=True)
    if bar:
        bar.close()

    ordered = [recs[e] for e in entries]
    line = summary_line(ordered)
    report = {
        "summary": line,
        "list": str(args.list),
        "out": str(out),
        "cache": str(cache),
        "seconds": round(time.monotonic() - t0, 1),
        "packages": len(ordered),
        "fetched": sum(1 for r in ordered if r["status"] == "fetched"),
        "from_cache": sum(1 for r in ordered if r["status"] == "fetched" and r.get("from_cache")),
        "font_files": sum(len(r.get("files", ())) for r in ordered if r["status"] == "fetched"),
        "dropped": dict(Counter(r["reason"] for r in ordered if r["status"] != "fetched")),
        "results": ordered,
    }
    atomic_json(out / "fetch-report.json", report)
    print(line, flush=True)
    if report["fetched"] == 0:
        print(f"fontsource: no package fetched, see {out / 'fetch-report.json'}",
              file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
