"""An outside reader: tesseract reads pangram lines set in a font, and the character error
rate says how legible the font is to someone who did not make it.

``font_cer(font_path, lines)`` sets each line with Pillow's FreeType (``ImageFont.truetype``,
48 px, black on white, a margin around), runs Debian's ``tesseract`` (``--psm 7``: one text
line) on it and returns the mean character error rate: Levenshtein distance between what was
read and the line, over the line's length, spaces collapsed. Lines use only letters and
spaces, the characters every generated font has.
"""
from __future__ import annotations

import io
import shutil
import subprocess

from PIL import Image, ImageDraw, ImageFont

PANGRAMS = ("The quick brown fox jumps over the lazy dog",
            "Pack my box with five dozen liquor jugs",
            "Sphinx of black quartz judge my vow",
            "JACKDAWS LOVE MY BIG SPHINX OF QUARTZ")
SIZE = 48


def available() -> bool:
    return shutil.which("tesseract") is not None


def render_line(font_path: str, text: str, size: int = SIZE) -> bytes:
    font = ImageFont.truetype(font_path, size)
    left, top, right, bottom = font.getbbox(text)
    pad = size // 2
    img = Image.new("L", (right - left + 2 * pad, bottom - top + 2 * pad), 255)
    ImageDraw.Draw(img).text((pad - left, pad - top), text, font=font, fill=0)
    buf = io.BytesIO()
    img.save(buf, "PNG")
    return buf.getvalue()


def read_line(png: bytes, timeout: float = 60) -> str:
    r = subprocess.run(["tesseract", "stdin", "stdout", "--psm", "7", "-l", "eng"], input=png,
                       capture_output=True, timeout=timeout)
    return r.stdout.decode("utf-8", "replace")


def distance(a: str, b: str) -> int:
    """Levenshtein distance (insertions, deletions, substitutions)."""
    prev = list(range(len(b) + 1))
    for i, ca in enumerate(a, 1):
        cur = [i]
        for j, cb in enumerate(b, 1):
            cur.append(min(prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (ca != cb)))
        prev = cur
    return prev[-1]


def cer(truth: str, read: str) -> float:
    truth, read = " ".join(truth.split()), " ".join(read.split())
    return distance(truth, read) / max(len(truth), 1)


def font_cer(font_path: str, lines=PANGRAMS) -> float:
    """The mean character error rate of tesseract on ``lines`` set in the font."""
    return sum(cer(line, read_line(render_line(font_path, line))) for line in lines) / len(lines)
