"""DeepVecFont, stage by stage: ``outline`` (glyphs, fonts, SVG in and OTF out) → ``data``
(the corpus, batches, style map, nearest outlines) → ``nets`` (the networks) → ``training``
→ ``synthesis`` (encode, decode, the candidate pool, refinement, the output folder) →
``report`` (evaluation, sheets, previews, benchmarks); ``cli`` holds the command lines.

This module owns the three things every stage shares: the torch thread count, how freed memory
is kept, and the paths of the shipped assets (the only place they are spelled)."""
import ctypes
import ctypes.util
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ASSETS = os.path.join(ROOT, "assets")
DEFAULT_CHECKPOINT = os.path.join(ASSETS, "deepvecfont.pt")
DEFAULT_STYLE_MAP = os.path.join(ASSETS, "style_map.npz")
DEFAULT_NEAREST = os.path.join(ASSETS, "nearest_outlines.npz")
DEFAULT_LETTER_BANK = os.path.join(ASSETS, "letter_bank.npz")
DEFAULT_ANALOGY = os.path.join(ASSETS, "analogy.pt")
DEFAULT_LETTER_TURNING = os.path.join(ASSETS, "letter_turning.npz")
DEFAULT_LETTER_INK = os.path.join(ASSETS, "letter_ink.npz")
DEFAULT_LICENCES = os.path.join(ASSETS, "font_licences.json")
DEFAULT_STYLE_DIRECTIONS = os.path.join(ASSETS, "style_directions.npz")
DEFAULT_CATEGORIES = os.path.join(ASSETS, "font_categories.npz")
EXAMPLES_DIR = os.path.join(ASSETS, "examples")


def cpu_threads(default: int | None = None) -> int:
    """Torch threads for the command-line tools: the core count, or DVF_THREADS where set
    (on a machine busy with a training run, one thread beats two that fight)."""
    return int(os.environ.get("DVF_THREADS", default or os.cpu_count() or 1))


_M_TRIM_THRESHOLD, _M_TOP_PAD, _M_MMAP_THRESHOLD = -1, -2, -3  # glibc's mallopt parameters
_MMAP_MAX = 32 << 20  # glibc's largest mmap threshold on 64-bit systems


def keep_freed_memory() -> bool:
    """Have glibc keep freed blocks of up to 32 MB for the next allocation instead of giving
    them back to the system (its default hands back every block over a threshold that starts
    at 128 KB): a font's rasterizer steps and renderings allocate and free gigabytes, and each
    block handed back is faulted in page by page when asked for again. One DejaVu Serif font of
    158 glyphs: 1.2–1.6 M page faults and 4–6 s of system time → 0.03–0.19 M and 0.6 s, the
    images decoded 32 at a time (``docs/measurements.md``, "A 158-glyph font in 15 s"). The
    process keeps its peak memory.
    False where the C library is not glibc (nothing changes)."""
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name)
        mallopt = libc.mallopt
    except (OSError, AttributeError, TypeError):
        return False
    return all(mallopt(k, v) for k, v in ((_M_MMAP_THRESHOLD, _MMAP_MAX), (_M_TRIM_THRESHOLD, 1 << 36),
                                          (_M_TOP_PAD, 256 << 20)))
