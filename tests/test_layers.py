"""Layers only look down: every `val_lerobot` import (top-level or inside a function) is read from the
source with `ast`, and a module that imports a module of a higher layer, or of another package of its
own layer, fails this test.

The layers, lowest first (a package may import its own modules and those of any lower layer):

- the foundation: `constants`, `errors` (what every layer names), then `actions` (the end-effector
  action dict of the Robot/Teleoperator API), `rollout` (the one rollout loop, written against the
  gymnasium API only), `options` (the typed `key=value` option parser, used by the CLIs and by the
  recipe layer), `seeds` (every seed derivation) and `draccus_help` (the faster help-text lookup that
  LeRobot's CLI parsers get from our plugins): they import nothing of the project but the first two;
- `sim` (the simulator) and `viz` (drawing episodes: needs only frames);
- `datasets`, `robots`, `teleoperators`: beside each other, none imports another;
- `envs`: what a policy acts in (the simulator, or a robot wrapped as an env) and the builders of
  LeRobot devices from options;
- `record`: recording sessions, a robot driven by a teleoperator into a dataset;
- `policies`, `rl`, `eval`, `recipes`: the learner, its loops, its evaluation, the recipe runner;
- `cli` (thin entry points) and `testing` (test doubles and local servers, which nothing in the package
  imports), beside each other at the top.
"""

from __future__ import annotations

import ast
from pathlib import Path

import val_lerobot

LAYERS: list[tuple[str, ...]] = [
    ("constants", "errors"),
    ("actions", "rollout", "options", "seeds", "draccus_help"),
    ("sim", "viz"),
    ("datasets", "robots", "teleoperators"),
    ("envs",),
    ("record",),
    ("policies",),
    ("rl",),
    ("eval",),
    ("recipes",),
    ("cli", "testing"),
]
RANK = {name: rank for rank, names in enumerate(LAYERS) for name in names}
ROOT = Path(val_lerobot.__file__).parent


def module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imported(source: str, package: str) -> list[tuple[int, str]]:
    """(line, dotted name) of every val_lerobot module or name a module of `package` imports."""
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            # `from val_lerobot import constants` imports val_lerobot.constants
            out += [(node.lineno, f"{module}.{a.name}") for a in node.names]
    return [(line, target) for line, target in out if target.split(".")[0] == "val_lerobot"]


def top(dotted: str) -> str | None:
    """The top-level package or module of `val_lerobot.X...` (None for the bare package)."""
    parts = dotted.split(".")
    return parts[1] if len(parts) > 1 else None


def test_every_top_level_module_has_a_layer():
    names = {p.stem if p.is_file() else p.name for p in ROOT.iterdir()
             if (p.suffix == ".py" and p.stem != "__init__") or (p.is_dir() and (p / "__init__.py").exists())}
    assert names - set(RANK) == set(), "give each new top-level module or package a layer in LAYERS"
    assert set(RANK) - names == set(), "LAYERS names a module the package no longer has"


def test_no_module_imports_a_higher_layer_or_a_sibling():
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        if path == ROOT / "__init__.py":
            # `import val_lerobot` registers the gymnasium ids, so the package root may import `sim` (and
            # the foundation), nothing above it
            me = "sim"
        else:
            me = top(module_name(path) + ".x") if path.parent == ROOT else top(module_name(path))
        name = module_name(path)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for line, target in imported(path.read_text(), package):
            other = top(target)
            if other is None or other == me or other not in RANK:  # `from val_lerobot import __version__`
                continue
            if RANK[other] >= RANK[me]:
                bad.append(f"{path.relative_to(ROOT.parent)}:{line} ({me}, layer {RANK[me]}) imports {target} "
                           f"({other}, layer {RANK[other]})")
    assert bad == [], "imports that do not look down:\n" + "\n".join(bad)


def test_the_checker_sees_lazy_and_relative_imports():
    # the test above can fail: an import inside a function, and a relative one, are both found
    source = "def f():\n    from val_lerobot.recipes import run\n    from ..cli import train\n    import val_lerobot.eval\n"
    found = imported(source, "val_lerobot.rl")
    assert found == [(2, "val_lerobot.recipes.run"), (3, "val_lerobot.cli.train"), (4, "val_lerobot.eval")]


def test_nothing_in_the_package_imports_the_lab_or_the_benchmarks():
    bad = []
    for path in sorted(ROOT.rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) and not node.level else [])
            bad += [f"{path.relative_to(ROOT.parent)}:{node.lineno} imports {n}" for n in names
                    if n.split(".")[0] in ("lab", "benchmarks")]
    assert bad == []
