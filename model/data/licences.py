"""Font licences: what a training font (or a reference font) may lend to a generated font,
and what licence a font made of several sources ends up under (``docs/licences.md``).

A licence **entry** is a plain dict, the same in ``index.json``, in the licence asset
(``model.cli.licences``) and in what the pipeline passes to ``model.synthesis.fontmeta``::

    {"class": "OFL", "name": "SIL Open Font License 1.1", "copyright": "Copyright 2010 …",
     "license": "<the whole licence text, unescaped>", "url": "https://openfontlicense.org",
     "reserved_names": ["Gentium"], "origin": "name table"}

``classify`` reads the class from, in order, a fontsource (SPDX) licence id, the font's
own licence text (name ID 13), licence URL (ID 14) and copyright (ID 0), and, where the font
says nothing (or only "GPL", which a cut ID 13 may have lost the font exception of), the
``License:`` field of its Debian package's machine-readable ``copyright`` file
(``debian_licence``). Classes (``CLASSES``), from the most permissive to the least:
public-domain, permissive (MIT, BSD, X11, ISC, zlib …), Apache-2.0, OFL, Bitstream-Vera,
UFL, LPPL (the GUST Font License is an LPPL), GPL-font-exception, GPL (and LGPL, AGPL),
other (a licence this module does not judge: IPA, CC BY-SA, Artistic …), unknown.

``allowed(entry, policy)``: the default policy ``"ofl"`` lends only glyphs whose licence
lets a derived font be shipped under the OFL-1.1 (``OFL_COMPATIBLE``); ``"any"`` lends
from every font; a set of classes lends from those. ``output_licence(classes_or_entries)``
is the licence the whole font can be shipped under — the first of ``OUTPUT_ORDER`` that
every part may be relicensed to — or, where none can (a GPL glyph beside an OFL one, an
unknown licence), a plain statement that the font is for private use.
"""
from __future__ import annotations

import fnmatch
import os
import re
from typing import NamedTuple

CLASSES = ("public-domain", "permissive", "Apache-2.0", "OFL", "Bitstream-Vera", "UFL", "LPPL",
           "GPL-font-exception", "GPL", "other", "unknown")
GENERATED = "generated"  # glyphs the model drew: no existing font's licence binds them
# classes whose terms let a derived font be shipped as a whole under the OFL-1.1 (see docs/licences.md)
OFL_COMPATIBLE = frozenset({"OFL", "Apache-2.0", "permissive", "public-domain"})
DEFAULT_POLICY = "ofl"
POLICIES = ("ofl", "any")

NAMES = {"public-domain": "Public domain (CC0, Unlicense or a dedication)",
         "permissive": "a permissive licence (MIT, BSD, X11 or alike)",
         "Apache-2.0": "Apache License 2.0", "OFL": "SIL Open Font License 1.1",
         "Bitstream-Vera": "Bitstream Vera Fonts licence", "UFL": "Ubuntu Font Licence 1.0",
         "LPPL": "LaTeX Project Public License (or the GUST Font License, an LPPL)",
         "GPL-font-exception": "GNU General Public License with the font exception",
         "GPL": "GNU General Public License", "other": "a licence this tool does not judge",
         "unknown": "licence unknown", GENERATED: "generated glyphs"}
URLS = {"public-domain": "https://creativecommons.org/publicdomain/zero/1.0/",
        "Apache-2.0": "https://www.apache.org/licenses/LICENSE-2.0", "OFL": "https://openfontlicense.org",
        "UFL": "https://ubuntu.com/legal/font-licence", "LPPL": "https://www.latex-project.org/lppl/",
        "GPL-font-exception": "https://www.gnu.org/licenses/gpl-faq.html#FontException",
        "GPL": "https://www.gnu.org/licenses/gpl-3.0.html"}
# the notice Google Fonts and fontbakery expect in name ID 13 of an OFL font, to the character
OFL_NOTICE = ("This Font Software is licensed under the SIL Open Font License, Version 1.1. "
              "This license is available with a FAQ at: https://openfontlicense.org")
# which parts each licence a whole font could be shipped under may take in (relicensed or as they are)
RELICENSABLE = {
    "OFL": {"OFL", "Apache-2.0", "permissive", "public-domain", GENERATED},
    "GPL-font-exception": {"GPL-font-exception", "Apache-2.0", "permissive", "public-domain", GENERATED},
    "GPL": {"GPL", "GPL-font-exception", "Apache-2.0", "permissive", "public-domain", GENERATED},
    "UFL": {"UFL", "permissive", "public-domain", GENERATED},
    "LPPL": {"LPPL", "permissive", "public-domain", GENERATED},
    "Bitstream-Vera": {"Bitstream-Vera", "permissive", "public-domain", GENERATED},
}
OUTPUT_ORDER = ("OFL", "GPL-font-exception", "GPL", "UFL", "LPPL", "Bitstream-Vera")
DOC_ROOT = "/usr/share/doc"
MAX_TEXT = 20000  # characters of a licence text kept (cut at a paragraph or sentence, never mid-word)

# SPDX ids and Debian short names (lower case, without "+", "-only", "-or-later")
_IDS = [
    (r"^(cc0|cc-0|public-?domain|unlicense|wtfpl\d*)", "public-domain"),
    (r"^(mit|expat|x11|isc|0?bsd|bsd-\d|zlib|bsl|boost|gnu-all-permissive|fsful|mit-0|postgresql)", "permissive"),
    (r"^apache", "Apache-2.0"),
    (r"^(ofl|sil-ofl|sil-1|sil open font|open font)", "OFL"),
    (r"^(bitstream-vera|bitstream vera|vera|dejavu)", "Bitstream-Vera"),
    (r"^(ufl|ubuntu-font)", "UFL"),
    (r"^(lppl|gust|latex)", "LPPL"),
    (r"^(gpl|gnu-gpl|lgpl|agpl|gpl\d)", "GPL"),
]


def decode_escapes(text: str) -> str:
    """A name-table string as a person reads it: PostScript's octal escapes (``\\050c\\051``
    → ``(c)``, ``\\012`` → a new line) and backslash-escaped parentheses and backslashes
    decoded; anything else is left alone."""
    if not text or "\\" not in text:
        return text or ""
    out = re.sub(r"\\([0-7]{3})", lambda m: chr(int(m.group(1), 8)), text)
    return re.sub(r"\\+([()\\])", r"\1", out)


def clean(text: str) -> str:
    """Decoded, with Windows and old Mac line ends made plain new lines and outer space trimmed."""
    return decode_escapes(text or "").replace("\r\n", "\n").replace("\r", "\n").strip()


def cut(text: str, n: int = MAX_TEXT) -> str:
    """``text`` at most ``n`` characters, cut at a paragraph, sentence or word end (never mid-word)."""
    if len(text) <= n:
        return text
    head = text[:n]
    for sep in ("\n\n", ". ", "\n", " "):
        k = head.rfind(sep)
        if k > n // 2:
            return head[:k + (1 if sep == ". " else 0)].rstrip() + " […]"
    return head.rsplit(None, 1)[0] + " […]"


def classify_id(licence_id: str | None) -> str | None:
    """The class of an SPDX id or a Debian ``License:`` short name (``GPL-2+ with Font
    exception``, ``OFL-1.1``, ``MIT or OFL-1.1``), or None where it names nothing known.
    A choice ("A or B") takes the more permissive of the two."""
    if not licence_id or not str(licence_id).strip():
        return None
    low = str(licence_id).strip().lower()
    if " or " in low:
        found = [classify_id(p) for p in re.split(r"\s+or\s+", low)]
        found = [f for f in found if f]
        return min(found, key=CLASSES.index) if found else None
    if " and " in low:  # every part binds: the strictest
        found = [classify_id(p) for p in re.split(r"\s+and\s+", low)]
        return max(found, key=lambda f: CLASSES.index(f or "unknown")) if found and all(found) else None
    for pattern, cls in _IDS:
        if re.match(pattern, low):
            if cls == "GPL" and ("font" in low and "exception" in low or "+fe" in low or "-fe" in low):
                return "GPL-font-exception"
            return cls
    if low in ("other", "custom", "proprietary") or low.startswith(("cc-by", "ipa", "artistic", "m+", "umefont",
                                                                      "gfdl", "arphic", "freeware", "commercial")):
        return "other"
    return None


_TEXT = [  # (pattern in the licence text, URL or copyright; class), the first that matches wins
    (r"ubuntu font licen[cs]e|ubuntu\.com/legal/.*font", "UFL"),
    (r"open font licen[cs]e|\bofl\b|openfontlicense\.org|scripts\.sil\.org/ofl", "OFL"),
    (r"apache licen[cs]e|apache\.org/licenses", "Apache-2.0"),
    (r"gust font licen[cs]e|gust\.org\.pl/.*licen|latex project public licen[cs]e|\blppl\b", "LPPL"),
    (r"bitstream vera|vera licen[cs]e|arev fonts|dejavu-fonts.*licen|dejavu.*/license", "Bitstream-Vera"),
    (r"(general public licen[cs]e|\bgnu gpl\b|\bgpl\b|gnu\.org/licenses/(a|l)?gpl)", "GPL"),
    (r"creativecommons\.org/publicdomain|\bcc0\b|unlicense|\b(in|into|to) (the )?public domain|"
     r"\b(is|are) (in )?(the )?public domain",
     "public-domain"),
    (r"\bmit licen[cs]e|opensource\.org/licenses/mit|\bbsd\b|\bx11 licen|\bzlib\b|\bisc licen|"
     r"permission is hereby granted, free of charge", "permissive"),
    (r"ipa font licen|creative ?commons|artistic licen|m\+ fonts|all rights reserved", "other"),
]


def classify_text(text: str | None, url: str | None = None, copyright: str | None = None) -> str | None:
    """The class a font's licence text (name ID 13), licence URL (ID 14) and copyright
    (ID 0) name, or None where they name none. "All rights reserved" alone (a copyright
    with no licence) is "other": the font's terms are elsewhere, and not free to assume."""
    body = " ".join(clean(x).lower() for x in (text, url) if x)
    for pattern, cls in _TEXT:
        if body and re.search(pattern, body):
            if cls == "GPL" and re.search(r"font exception|special exception|as a special exception|"
                                          r"exception.{0,80}(document|embed)", body, re.S):
                return "GPL-font-exception"
            if cls == "public-domain" and "bitstream" in body:
                return "Bitstream-Vera"  # DejaVu: "Bitstream Vera … DejaVu changes are in public domain"
            return cls
    cr = clean(copyright).lower()
    if cr and re.search(r"open font licen[cs]e|reserved font name", cr):
        return "OFL"
    return None


def reserved_names(*texts: str) -> list:
    """The Reserved Font Names an OFL font declares ("with Reserved Font Name 'Gentium'",
    "Reserved Font Names "Source" and "Sans""), and "Bitstream" and "Vera" for the Vera licence's
    own renaming condition: names a derived font must not use."""
    found = []
    for t in texts:
        t = clean(t)
        for m in re.finditer(r"reserved\s+font\s+names?\s*:?\s*(.+?)(?:\.(?:\s|$)|\n|$)", t, re.I):
            quoted = re.findall(r"[\"'“”‘’]([^\"'“”‘’]+)[\"'“”‘’]", m.group(1))
            for name in quoted or [m.group(1)]:
                name = name.strip(" ,.;")
                if name and len(name) <= 40 and name.lower() not in ("none", "n/a"):
                    found.append(name)
        # the Vera licence's and its kin's (Arev) own condition: "renamed to names not containing
        # either the words "Bitstream" or the word "Vera""
        for m in re.finditer(r"renamed\s+to\s+names\s+not\s+containing(.+?)(?:\.\s|\.$|$)", t, re.I | re.S):
            found += [n.strip() for n in re.findall(r"[\"“”]([^\"“”]{1,40})[\"“”]", m.group(1))]
    return list(dict.fromkeys(found))


def copyright_lines(text: str) -> str:
    """The copyright statements of a licence text ("Copyright (c) 2003 by Bitstream, Inc. All
    Rights Reserved."), each to its sentence's end, or "" where it holds none."""
    found = []
    for m in re.finditer(r"(?:copyright|\(c\)|©)[^\n]*", clean(text), re.I):
        line = " ".join(m.group(0).split())
        end = re.search(r"all rights reserved\.?", line, re.I)
        line = line[:end.end()] if end else cut(line, 300)
        if len(line) > 12 and re.search(r"\d{4}", line) and line not in found:
            found.append(line)
        if len(found) >= 4:
            break
    return " ".join(found)


# ------------------------------------------------------------------ Debian copyright files


def _paragraphs(text: str) -> list:
    """The paragraphs of a DEP-5 file as dicts (field → value; continuation lines joined
    with new lines, a lone "." a blank line)."""
    out, cur, key = [], {}, None
    for line in text.splitlines() + [""]:
        if not line.strip():
            if cur:
                out.append(cur)
            cur, key = {}, None
        elif line[0] in " \t" and key:
            cur[key] += "\n" + ("" if line.strip() == "." else line.strip())
        elif ":" in line:
            key, _, value = line.partition(":")
            key = key.strip().lower()
            cur[key] = value.strip()
        else:
            key = None
    return out


def debian_licence(package: str, filename: str = "", doc_root: str = DOC_ROOT) -> dict | None:
    """What a Debian package's machine-readable ``copyright`` file says of a font file it
    installs: {"id", "text", "copyright"} of the last ``Files:`` paragraph whose patterns
    match the file's name (DEP-5's rule; ``debian/*`` paragraphs are the packaging's, not
    the font's), with the licence's text from its own paragraph where the field holds only
    the name; None where the package has no such file (not installed, or not DEP-5)."""
    if not package or "/" in package or package.startswith("."):
        return None
    path = os.path.join(doc_root, package, "copyright")
    try:
        with open(path, encoding="utf-8", errors="replace") as f:
            text = f.read(2_000_000)
    except OSError:
        return None
    paras = _paragraphs(text)
    if not paras or "format" not in paras[0] and "files" not in text.lower():
        return None
    texts = {}
    for p in paras:
        if "license" in p and "files" not in p:
            name, _, body = p["license"].partition("\n")
            texts.setdefault(name.strip().lower(), body.strip())
    base = os.path.basename(filename or "")
    hit = None
    for p in paras:
        if "files" not in p or "license" not in p:
            continue
        patterns = p["files"].split()
        if all(x.startswith("debian/") for x in patterns):
            continue
        if not base or any(fnmatch.fnmatch(base, x.rsplit("/", 1)[-1]) for x in patterns):
            hit = p  # the last match wins
    if hit is None:
        return None
    name, _, body = hit["license"].partition("\n")
    return {"id": name.strip(), "text": body.strip() or texts.get(name.strip().lower(), ""),
            "copyright": " ".join(hit.get("copyright", "").split("\n"))}


# ------------------------------------------------------------------------- entries


def entry(license_text: str = "", url: str = "", copyright: str = "", licence_id: str | None = None,
          package: str | None = None, path: str = "", doc_root: str = DOC_ROOT) -> dict:
    """The licence entry of one font from what it says of itself and where it came from
    (``licence_id``: a fontsource SPDX id; ``package``: its Debian package, whose copyright
    file is read where the font says nothing, or only "GPL")."""
    text, url, cr = clean(license_text), clean(url), clean(copyright)
    cls, origin = classify_id(licence_id), "fontsource licence id"
    if cls is None:
        cls, origin = classify_text(text, url, cr), "name table"
    if cls in (None, "GPL", "other") and package:
        deb = debian_licence(package, path, doc_root)
        found = (classify_id(deb["id"]) or classify_text(deb["text"])) if deb else None
        if found and (cls is None or found == "GPL-font-exception" or (cls == "other" and found != "other")):
            cls, origin = found, f"Debian copyright file of {package}"
            text = text or clean(deb["text"])
            cr = cr or clean(deb["copyright"])
    if not cr:  # many fonts put their copyright in the licence record only
        cr = copyright_lines(text)
    cls = cls or "unknown"
    if cls == "unknown":
        origin = "nothing the font or its package says"
    return {"class": cls, "name": NAMES[cls], "copyright": cut(cr, 2000), "license": cut(text),
            "url": url or URLS.get(cls, ""), "reserved_names": reserved_names(cr, text), "origin": origin}


def entry_from_meta(meta: dict, doc_root: str = DOC_ROOT) -> dict:
    """The entry of a font of a corpus ``index.json`` (its ``license``, ``license_text``,
    ``license_url``, ``copyright``, ``source``, ``package``, ``path``)."""
    spdx = meta.get("license") if meta.get("source") == "fontsource" else None
    text = meta.get("license_text") or ("" if spdx else meta.get("license") or "")
    pkg = meta.get("package") if meta.get("source") == "debian" else None
    return entry(text, meta.get("license_url") or "", meta.get("copyright") or "", spdx, pkg,
                 meta.get("path") or "", doc_root)


def as_entry(value) -> dict:
    """An entry from what a caller holds: an entry already, or a bare licence text (what a
    style map's ``meta["license"]`` keeps)."""
    if isinstance(value, dict) and "class" in value:
        return value
    if isinstance(value, dict):
        return entry(value.get("license", ""), value.get("url", ""), value.get("copyright", ""),
                     value.get("licence_id"))
    text = str(value or "").strip()
    if text and len(text) <= 40 and not any(ch.isspace() for ch in text) and classify_id(text):
        return entry("", "", "", text)  # an SPDX id, as a style map keeps a fontsource font's ("OFL-1.1")
    return entry(text)


def allowed(value, policy=DEFAULT_POLICY) -> bool:
    """Whether a font with this licence entry (or text) may lend glyphs under ``policy``:
    "ofl" (the default: ``OFL_COMPATIBLE``), "any", or a collection of classes."""
    cls = as_entry(value)["class"]
    if policy == "any":
        return True
    if policy in (None, "ofl", DEFAULT_POLICY):
        return cls in OFL_COMPATIBLE
    if isinstance(policy, str):
        raise ValueError(f"unknown licence policy {policy!r} (one of {', '.join(POLICIES)})")
    return cls in set(policy)


def check_policy(policy: str) -> str:
    """``policy`` if it is one of ``POLICIES`` (for argument checks), else ValueError."""
    if policy not in POLICIES:
        raise ValueError(f"--licences {policy}: one of {', '.join(POLICIES)}")
    return policy


def strictest(classes) -> str:
    """The least permissive class of ``classes`` (``CLASSES`` order; "generated" counts as none)."""
    found = [c for c in classes if c in CLASSES]
    return max(found, key=CLASSES.index) if found else GENERATED


class OutputLicence(NamedTuple):
    """The licence a whole font is shipped under: ``name``, ``text`` (name ID 13), ``url``
    (ID 14), ``cls`` (a class of ``OUTPUT_ORDER``, or "none" where no single licence covers
    every part) and ``problems`` (why not, for a person)."""

    name: str
    text: str
    url: str
    cls: str
    problems: tuple = ()


def output_licence(parts) -> OutputLicence:
    """The licence of a font made of ``parts`` (licence entries, texts or class names; the
    model's own glyphs are "generated"): the first licence of ``OUTPUT_ORDER`` every part may
    be shipped under; the OFL for generated glyphs alone. Its text is the OFL's standard
    notice, or the whole text of the part that carries the licence (its own words name the
    version). Where no licence covers every part, the text says plainly that the font is for
    private use and why."""
    entries = [{"class": p} if isinstance(p, str) and (p in CLASSES or p == GENERATED) else as_entry(p)
               for p in parts]
    classes = {e["class"] for e in entries} or {GENERATED}
    for cls in OUTPUT_ORDER:
        if classes <= RELICENSABLE[cls]:
            if cls == "OFL":
                return OutputLicence(NAMES["OFL"], OFL_NOTICE, URLS["OFL"], "OFL")
            carrier = next(e for e in entries if e["class"] == cls)
            text = carrier.get("license") or f"This font is licensed under the {NAMES[cls]}."
            return OutputLicence(NAMES[cls], text, carrier.get("url") or URLS.get(cls, ""), cls)
    problems = []
    unknown = sorted(classes & {"unknown", "other"})
    if unknown:
        problems.append("the licence of some glyphs is " + " or ".join(
            "unknown" if c == "unknown" else "one this tool cannot judge" for c in unknown))
    copyleft = sorted((classes - {"unknown", "other", GENERATED}) - {"Apache-2.0", "permissive", "public-domain"},
                      key=CLASSES.index)
    if len(copyleft) > 1:
        problems.append("the licences " + ", ".join(NAMES[c] for c in copyleft) +
                        " each require the whole font under their own terms")
    text = ("This font is for private use only: it may not be distributed, because " + "; and ".join(problems) +
            ". PROVENANCE.txt names the font each glyph came from and that font's licence.")
    return OutputLicence("no single licence (private use only)", text, "", "none", tuple(problems))
