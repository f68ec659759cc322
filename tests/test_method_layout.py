"""The method readable from its files, held: below the studio no function takes the studio
(the library, the brief and the settings travel instead), the pipeline fits on a few screens,
every tuned number of model/synthesis/ lives in ``settings.py``, and the app reaches the model
only through its public entry points."""
import ast
import dataclasses
import glob
import os

import pytest

from model.synthesis.settings import DEFAULTS, LIMITS, Settings

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BELOW_THE_STUDIO = [p for folder in ("synthesis", "data", "outline", "nets")
                    for p in glob.glob(os.path.join(ROOT, "model", folder, "**", "*.py"), recursive=True)
                    if not p.endswith(os.path.join("synthesis", "studio.py"))]
# the differentiable rasterizer's numerical constants: memory chunking, float epsilons, the
# sigmoid's saturation and the size below which a kernel is not compiled — no knob of the method
ENGINE = {("raster.py", "_SATURATION"), ("raster.py", "_Y_BANDS"), ("raster.py", "_CHUNK"),
          ("raster.py", "_EPS_LEN2"), ("raster.py", "_PROBE"), ("raster.py", "_COMPILE_MIN"),
          ("structure.py", "_TINY")}
# what app/ may import of model/: the studio (the door), the settings and their limits, the
# previews, the canvas and character set, SVG placement's ranges, the asset paths
PUBLIC = {"model", "model.synthesis.studio", "model.synthesis.settings", "model.synthesis.limits",
          "model.synthesis.fontmeta", "model.report.preview", "model.outline.charset", "model.outline.glyph",
          "model.outline.fonts", "model.outline.svg.placement"}


def _rel(path):
    return os.path.relpath(path, ROOT)


def _numeric(v) -> bool:
    if isinstance(v, ast.Constant):
        return isinstance(v.value, (int, float)) and not isinstance(v.value, bool)
    if isinstance(v, (ast.Tuple, ast.List, ast.Set)):
        return any(_numeric(e) for e in v.elts)
    if isinstance(v, ast.Dict):
        return any(_numeric(e) for e in v.values)
    if isinstance(v, ast.BinOp):
        return _numeric(v.left) or _numeric(v.right)
    if isinstance(v, ast.UnaryOp):
        return _numeric(v.operand)
    return False


@pytest.mark.parametrize("path", BELOW_THE_STUDIO, ids=_rel)
def test_no_function_below_the_studio_takes_the_studio(path):
    tree = ast.parse(open(path).read())
    takers = [n.name for n in ast.walk(tree) if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
              and any(a.arg == "studio" for a in n.args.args + n.args.kwonlyargs)]
    assert not takers, f"{_rel(path)}: {takers} take the studio"


def test_the_pipeline_is_a_few_screens():
    n = len(open(os.path.join(ROOT, "model", "synthesis", "pipeline.py")).read().splitlines())
    assert n <= 250, n


def test_every_tuned_number_of_the_synthesis_is_a_setting():
    found = []
    for path in sorted(glob.glob(os.path.join(ROOT, "model", "synthesis", "*.py"))):
        if path.endswith("settings.py"):
            continue
        for node in ast.parse(open(path).read()).body:
            if isinstance(node, (ast.Assign, ast.AnnAssign)) and node.value is not None and _numeric(node.value):
                targets = node.targets if isinstance(node, ast.Assign) else [node.target]
                for t in targets:
                    if isinstance(t, ast.Name) and (os.path.basename(path), t.id) not in ENGINE:
                        found.append(f"{_rel(path)}:{node.lineno} {t.id}")
    assert not found, found


def test_settings_are_frozen_and_every_field_says_why():
    with pytest.raises(dataclasses.FrozenInstanceError):
        DEFAULTS.samples = 3  # a sweep makes a new one: dataclasses.replace
    src = open(os.path.join(ROOT, "model", "synthesis", "settings.py")).read().splitlines()
    for f in dataclasses.fields(Settings) + dataclasses.fields(type(LIMITS)):
        line = next(s for s in src if s.strip().startswith(f"{f.name}:"))
        assert "#" in line, f"{f.name}: no line of why"
    assert dataclasses.replace(DEFAULTS, turn_weight=0.4).turn_weight == 0.4 and DEFAULTS.turn_weight == 0.3


def test_the_app_imports_only_public_model_entry_points():
    bad = []
    for path in sorted(glob.glob(os.path.join(ROOT, "app", "*.py"))):
        for node in ast.walk(ast.parse(open(path).read())):
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
                # ``from model.report import preview``: the module imported is model.report.preview
                names = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in PUBLIC else node.module
                         for a in node.names]
            else:
                names = []
            for name in names:
                if (name == "model" or name.startswith("model.")) and name not in PUBLIC:
                    bad.append(f"{_rel(path)}:{node.lineno} {name}")
    assert not bad, bad
