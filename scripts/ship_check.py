"""Judge generated output folders with the tools a font is shipped past: OTS
(opentype-sanitizer), fontbakery's universal and Google Fonts profiles (offline) and FontForge's
validate, and print one line per font plus a JSON summary.

    python scripts/ship_check.py OUT_DIR [OUT_DIR ...] [--json report.json]

The Google Fonts profile needs fontbakery's googlefonts extras (``pip install shaperglot
beautifulsoup4 gfsubsets lxml axisregistry collidoscope stringbrewer``: the pinned extra of
fontbakery 1.1.0 does not resolve). Google Fonts checks that judge the Google Fonts collection's own conventions rather than the
font are listed as not applicable (``GF_POLICY``), with why; checks that need a METADATA.pb,
a google/fonts repository layout or the internet are SKIPped by fontbakery itself offline.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from collections import Counter

# checks of the Google Fonts profile that judge the collection's conventions, not the font
GF_POLICY = {
    "googlefonts/canonical_filename": "the output contract names the files font.otf / font.ttf",
    "googlefonts/glyph_coverage": "GF Latin Core is wider than the checkpoint's 75 characters",
    "googlefonts/vertical_metrics": "GF's 1.2 em minimum line height; the font keeps its reference's line height",
    "googlefonts/font_copyright": "GF's 'Copyright YYYY The X Project Authors (url)' form; ID 0 keeps the "
                                  "source fonts' own copyright lines",
    "googlefonts/family_name_compliance": "CamelCase or abbreviations in the reference's own family name "
                                          "(DejaVu, IBM …): --family chooses another",
}
# fontbakery 1.1.0 bugs (upstream issues): static italics without a roman in the same run, and the
# monospace check reading a 'glyf' table a CFF font does not have
FB_BUGS = {
    "opentype/STAT/ital_axis": "fontbakery #4998: FAILs every static italic checked without its roman",
    "opentype/monospace": "fontbakery #5040/#5030: ERROR on a CFF font (reads the 'glyf' table); fixed upstream",
}


def fontbakery(profile: str, path: str) -> dict:
    """{check id: result} of one fontbakery profile, offline."""
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "fb.json")
        cmd = [sys.executable, "-m", "fontbakery", profile, "--json", report, path]
        cmd[4:4] = ["-x", "fontdata_namecheck"] if profile == "check-universal" else ["--skip-network"]
        subprocess.run(cmd, capture_output=True, text=True, timeout=900)
        with open(report) as f:
            d = json.load(f)
    return {c["key"][1].split(":", 1)[1].rstrip(">"): c["result"] for s in d["sections"] for c in s["checks"]}


def ots(path: str) -> bool:
    """Whether OTS (the opentype-sanitizer package's ots-sanitize) passes the font."""
    import ots as opentype_sanitizer

    with tempfile.TemporaryDirectory() as tmp:
        r = opentype_sanitizer.sanitize(path, os.path.join(tmp, "out"), capture_output=True, text=True)
    return r.returncode == 0


def fontforge(path: str) -> dict | None:
    """FontForge validate's flags summed over the glyphs (``model.report.outline_quality``)."""
    sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    from model.report.outline_quality import fontforge_counts

    return fontforge_counts(path)


def judge(folder: str) -> dict:
    out = {"folder": folder}
    for fmt in ("otf", "ttf"):
        path = os.path.join(folder, f"font.{fmt}")
        u, g = fontbakery("check-universal", path), fontbakery("check-googlefonts", path)
        out[fmt] = {
            "ots": ots(path), "fontforge": fontforge(path),
            "universal": dict(Counter(u.values())), "googlefonts": dict(Counter(g.values())),
            "universal_bad": {k: v for k, v in u.items() if v in ("FAIL", "ERROR")},
            "googlefonts_bad": {k: v for k, v in g.items() if v in ("FAIL", "ERROR")},
        }
        known = {**GF_POLICY, **FB_BUGS}
        out[fmt]["googlefonts_bad_applicable"] = {k: v for k, v in out[fmt]["googlefonts_bad"].items()
                                                  if k not in known}
        out[fmt]["universal_bad_applicable"] = {k: v for k, v in out[fmt]["universal_bad"].items()
                                                if k not in FB_BUGS}
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python scripts/ship_check.py")
    p.add_argument("folders", nargs="+")
    p.add_argument("--json")
    a = p.parse_args(argv)
    results = []
    for folder in a.folders:
        r = judge(folder)
        results.append(r)
        for fmt in ("otf", "ttf"):
            x = r[fmt]
            print(f"{os.path.basename(folder.rstrip('/'))} {fmt}: OTS {'ok' if x['ots'] else 'FAIL'}, FontForge "
                  f"{ {k: v for k, v in (x['fontforge'] or {}).items() if v} }, "
                  f"universal {x['universal'].get('FAIL', 0)} FAIL "
                  f"{x['universal'].get('ERROR', 0)} ERROR {sorted(x['universal_bad'])}, googlefonts "
                  f"{x['googlefonts'].get('FAIL', 0)} FAIL {x['googlefonts'].get('ERROR', 0)} ERROR, applicable "
                  f"{sorted(x['googlefonts_bad_applicable'])}", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"results": results, "not_applicable": GF_POLICY, "fontbakery_bugs": FB_BUGS}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
