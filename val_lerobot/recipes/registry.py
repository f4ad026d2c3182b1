"""Find a recipe YAML by name and resolve it, with command-line overrides, into a RecipeConfig."""

from __future__ import annotations

import logging
from pathlib import Path

import yaml

from val_lerobot.options import parse_args, split_argv
from val_lerobot.errors import ArgsError
from val_lerobot.recipes.config import RecipeConfig

log = logging.getLogger(__name__)

RECIPE_DIRS = (Path.cwd() / "recipes", Path(__file__).resolve().parents[2] / "recipes")
"""Where recipe YAMLs are looked up: ./recipes, then the recipes/ folder of this checkout."""


def available_recipes() -> list[str]:
    names = {p.stem for d in RECIPE_DIRS if d.is_dir() for p in d.glob("*.yaml")}
    return sorted(names)


def recipe_path(name: str) -> Path:
    if name.endswith((".yaml", ".yml")):
        path = Path(name)
        if not path.is_file():
            raise ArgsError(f"recipe file {path} does not exist")
        return path
    for d in RECIPE_DIRS:
        if (d / f"{name}.yaml").is_file():
            return d / f"{name}.yaml"
    raise ArgsError(f"unknown recipe '{name}'; accepted values are {', '.join(available_recipes())}")


def load_recipe(argv: list[str]) -> RecipeConfig:
    """`recipe=NAME key.sub=value ...` -> RecipeConfig (YAML values, then overrides on top)."""
    flat = split_argv(argv)
    name = flat.pop("recipe", None)
    if name is None:
        raise ArgsError(f"give recipe=NAME; accepted values are {', '.join(available_recipes())}")
    path = recipe_path(name)
    base = read_recipe(path)
    base.setdefault("name", path.stem)
    for key in flat:
        _warn_list_replaced(key, base, path.stem)
    rest = [f"{k}={v}" for k, v in flat.items()]
    return parse_args(RecipeConfig, rest, base=base)


EXTENDS = "extends"
"""A recipe's key naming the recipe it starts from: its own keys then override that one's, section by section."""


def read_recipe(path: Path, seen: tuple[Path, ...] = ()) -> dict:
    """A recipe file as one mapping, with what it `extends:` merged underneath (recursively)."""
    if path in seen:
        raise ArgsError(f"recipe {path.stem} extends itself ({' -> '.join(p.stem for p in (*seen, path))})")
    try:
        own = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as e:
        raise ArgsError(f"recipe {path} is not valid YAML: {e}") from e
    if not isinstance(own, dict):
        raise ArgsError(f"recipe {path} must be a mapping of options, got {type(own).__name__}")
    parent = own.pop(EXTENDS, None)
    if parent is None:
        return own
    if not isinstance(parent, str):
        raise ArgsError(f"recipe {path}: extends must name one recipe, got {parent!r}")
    return _merged(read_recipe(recipe_path(parent), (*seen, path)), own)


def _merged(base: dict, over: dict) -> dict:
    """`over` on top of `base`, mappings merged key by key, anything else (lists included) replaced."""
    out = dict(base)
    for k, v in over.items():
        out[k] = _merged(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def _warn_list_replaced(key: str, base: dict, recipe: str) -> None:
    """A list given on the command line replaces the recipe's list: say so when the recipe had one."""
    node: object = base
    for part in key.removeprefix("--").split("."):
        if not isinstance(node, dict) or part not in node:
            return
        node = node[part]
    if isinstance(node, list) and node:
        log.warning("%s=... replaces recipe %s's %s %s (list values are not merged; repeat them to keep them)",
                    key, recipe, key, node)
