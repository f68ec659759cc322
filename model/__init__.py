"""DeepVecFont, stage by stage: ``outline`` (glyphs, fonts, SVG in and OTF out) → ``data``
(the corpus, batches, style map, nearest outlines) → ``nets`` (the networks) → ``training``
→ ``synthesis`` (encode, decode, the candidate pool, refinement, the output folder) →
``report`` (evaluation, sheets, previews, benchmarks); ``cli`` holds the command lines.

This module owns the two things every stage shares: the torch thread count and the paths of
the shipped assets (the only place they are spelled)."""
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ASSETS = os.path.join(ROOT, "assets")
DEFAULT_CHECKPOINT = os.path.join(ASSETS, "deepvecfont.pt")
DEFAULT_STYLE_MAP = os.path.join(ASSETS, "style_map.npz")
DEFAULT_NEAREST = os.path.join(ASSETS, "nearest_outlines.npz")
DEFAULT_LETTER_BANK = os.path.join(ASSETS, "letter_bank.npz")
DEFAULT_ANALOGY = os.path.join(ASSETS, "analogy.pt")
DEFAULT_LETTER_TURNING = os.path.join(ASSETS, "letter_turning.npz")
DEFAULT_LICENCES = os.path.join(ASSETS, "font_licences.json")
DEFAULT_STYLE_DIRECTIONS = os.path.join(ASSETS, "style_directions.npz")
DEFAULT_CATEGORIES = os.path.join(ASSETS, "font_categories.npz")
EXAMPLES_DIR = os.path.join(ASSETS, "examples")


def cpu_threads(default: int | None = None) -> int:
    """Torch threads for the command-line tools: the core count, or DVF_THREADS where set
    (on a machine busy with a training run, one thread beats two that fight)."""
    return int(os.environ.get("DVF_THREADS", default or os.cpu_count() or 1))
