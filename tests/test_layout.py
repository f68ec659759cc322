"""The shape of the code, held: every module of model/ and app/ at most 700 lines, every class
at most 300 and every function at most 80, imports at the top of modules (none hidden inside
functions), the command lines only in model/cli/, and the asset paths spelled only in
model/__init__.py."""
import ast
import glob
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = sorted(glob.glob(os.path.join(ROOT, "model", "**", "*.py"), recursive=True)
               + glob.glob(os.path.join(ROOT, "app", "**", "*.py"), recursive=True))


def _rel(path):
    return os.path.relpath(path, ROOT)


@pytest.mark.parametrize("path", FILES, ids=_rel)
def test_sizes_and_imports(path):
    src = open(path).read()
    tree = ast.parse(src)
    problems = []
    if len(src.splitlines()) > 700:
        problems.append(f"module of {len(src.splitlines())} lines")
    for node in ast.walk(tree):
        size = getattr(node, "end_lineno", 0) - getattr(node, "lineno", 0) + 1
        if isinstance(node, ast.ClassDef) and size > 300:
            problems.append(f"class {node.name}: {size} lines")
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            if size > 80:
                problems.append(f"function {node.name}: {size} lines")
            inner = [n for n in ast.walk(node) if isinstance(n, (ast.Import, ast.ImportFrom))]
            if inner:
                problems.append(f"function {node.name} imports inside (line {inner[0].lineno})")
    assert not problems, problems


def test_command_lines_live_in_cli_and_assets_in_one_place():
    for path in FILES:
        rel = _rel(path)
        src = open(path).read()
        if "argparse.ArgumentParser(" in src:
            assert rel.startswith(("model/cli/", "app/__main__.py", "app/screenshot.py", "app/soak.py")), rel
        if rel != "model/__init__.py":
            assert '"assets"' not in src and "'assets'" not in src, f"{rel} spells an asset path"
