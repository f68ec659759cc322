"""The shape of the code, held: every module of model/ and app/ at most 700 lines, every class
at most 300 and every function at most 80, imports at the top of modules (none hidden inside
functions), the command lines only in model/cli/, the asset paths spelled only in
model/__init__.py, and README.md's module list naming every module of model/synthesis/."""
import ast
import glob
import os
import re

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
            assert rel.startswith(("model/cli/", "app/__main__.py", "app/screenshot.py", "app/soak.py",
                                   "app/bench_page.py")), rel
        if rel != "model/__init__.py":
            assert '"assets"' not in src and "'assets'" not in src, f"{rel} spells an asset path"


def _how_it_works_block(readme: str) -> list[str]:
    """The lines of the code block (indented or fenced) in README.md's "How it works"
    section, their block indentation removed."""
    lines = readme.splitlines()
    start = next(i for i, line in enumerate(lines) if line.strip().lower() == "## how it works")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    section = lines[start + 1:end]
    fence = next((i for i, line in enumerate(section) if line.lstrip().startswith("```")), None)
    if fence is not None:
        close = next(i for i in range(fence + 1, len(section)) if section[i].lstrip().startswith("```"))
        return section[fence + 1:close]
    first = next(i for i, line in enumerate(section) if line.startswith("    ") and line.strip())
    block = []
    for line in section[first:]:
        if line.strip() and not line.startswith("    "):
            break
        block.append(line[4:])
    while block and not block[-1].strip():
        block.pop()
    return block


def _listed_modules(block: list[str], folder: str) -> set[str]:
    """The names an entry of the block lists for ``folder``: its first line starts with the
    folder, the lines after it indented deeper continue it until the next ``model/`` or
    ``app/`` entry; comments in parentheses and prose before a colon are left out, the names
    are split at commas."""
    start = next(i for i, line in enumerate(block) if line.split() and line.split()[0] == folder)
    column = len(block[start]) - len(block[start].lstrip())
    text = [block[start].strip()[len(folder):]]
    for line in block[start + 1:]:
        indent = len(line) - len(line.lstrip())
        if not line.strip() or indent <= column or line.lstrip().startswith(("model/", "app/")):
            break
        text.append(line.strip())
    joined = " ".join(text)
    while True:  # parentheses, innermost first
        stripped = re.sub(r"\([^()]*\)", " ", joined)
        if stripped == joined:
            break
        joined = stripped
    items = [item.rsplit(":", 1)[-1] for item in joined.split(",")]  # "argparse only: generate"
    return {item.split()[0] for item in items if item.split()}


def _modules_in(folder: str) -> set[str]:
    """A folder's modules (``*.py`` but ``__init__``) and its subpackages (as ``name/``)."""
    path = os.path.join(ROOT, folder)
    names = set()
    for entry in os.listdir(path):
        full = os.path.join(path, entry)
        if entry.endswith(".py") and entry != "__init__.py":
            names.add(entry[:-3])
        elif os.path.isdir(full) and not entry.startswith(("_", ".")) and glob.glob(os.path.join(full, "*.py")):
            names.add(entry + "/")
    return names


def test_the_readmes_module_list_names_every_synthesis_module():
    block = _how_it_works_block(open(os.path.join(ROOT, "README.md"), encoding="utf-8").read())
    listed, present = _listed_modules(block, "model/synthesis/"), _modules_in("model/synthesis")
    missing, extra = sorted(present - listed), sorted(listed - present)
    assert not missing and not extra, (
        f"README.md's \"How it works\" list for model/synthesis/: missing {missing or 'none'} "
        f"(modules that exist but are not listed), names {extra or 'none'} that do not exist")
