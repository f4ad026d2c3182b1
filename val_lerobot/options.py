"""Typed command-line options for every val-* command: `--a.b=value` and bare `a.b=value`.

Each command describes its options as a (nested) dataclass whose fields carry an attribute
docstring (a string literal on the line after the field). `parse_args(Config, argv)` turns
`a.b=1` / `--a.b=1` / `--a.b 1` into a validated instance. Unknown keys and values that do
not fit the field's type raise `ArgsError`, which `run_cli` (like any `UserError`) prints as one line and turns
into exit status 2. `--help` lists every key with its type, default and docstring.
"""

from __future__ import annotations

import ast
import dataclasses
import difflib
import enum
import inspect
import sys
import textwrap
import types
import typing
from pathlib import Path
from typing import Any, Callable, TypeVar

from val_lerobot.errors import ArgsError, UserError

T = TypeVar("T")

EXIT_USAGE = 2
"""Exit status for anything the user got wrong on the command line (as argparse uses)."""


class HelpRequested(Exception):
    """Raised by parse_args when --help/-h is given; carries the help text."""


# --------------------------------------------------------------------------- introspection


def field_docs(cls: type) -> dict[str, str]:
    """Attribute docstrings of a dataclass: the string literal right after each field."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if not dataclasses.is_dataclass(klass):
            continue
        try:
            source = textwrap.dedent(inspect.getsource(klass))
        except (OSError, TypeError):
            continue
        body = ast.parse(source).body[0].body  # type: ignore[attr-defined]
        for node, nxt in zip(body, body[1:] + [None]):
            if (
                isinstance(node, ast.AnnAssign)
                and isinstance(node.target, ast.Name)
                and isinstance(nxt, ast.Expr)
                and isinstance(getattr(nxt, "value", None), ast.Constant)
                and isinstance(nxt.value.value, str)
            ):
                docs[node.target.id] = " ".join(nxt.value.value.split())
    return docs


def _hints(cls: type) -> dict[str, Any]:
    return typing.get_type_hints(cls)


def _is_dataclass_type(tp: Any) -> bool:
    return isinstance(tp, type) and dataclasses.is_dataclass(tp)


def _strip_optional(tp: Any) -> tuple[Any, bool]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1 and len(typing.get_args(tp)) == 2:
            return args[0], True
    return tp, False


def type_name(tp: Any) -> str:
    """A short human-readable name of a type annotation, for help and error messages."""
    inner, optional = _strip_optional(tp)
    origin = typing.get_origin(inner)
    if origin is typing.Literal:
        name = "{" + ",".join(str(a) for a in typing.get_args(inner)) + "}"
    elif isinstance(inner, type) and issubclass(inner, enum.Enum):
        name = "{" + ",".join(m.value for m in inner) + "}"
    elif origin in (list, tuple):
        args = [a for a in typing.get_args(inner) if a is not Ellipsis]
        name = f"{origin.__name__}[{type_name(args[0]) if args else 'str'}]"
    elif origin is dict or inner is dict:
        name = "group of sub-keys"
    elif isinstance(inner, type):
        name = inner.__name__
    else:
        name = str(inner)
    return f"{name} or none" if optional else name


# --------------------------------------------------------------------------- value parsing

_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}
_NONE = {"none", "null", "~"}


def parse_value(key: str, raw: Any, tp: Any) -> Any:
    """Convert a raw value (a CLI string, or a YAML scalar/list) to the annotated type."""
    inner, optional = _strip_optional(tp)
    if optional and (raw is None or (isinstance(raw, str) and raw.strip().lower() in _NONE)):
        return None
    origin = typing.get_origin(inner)
    expected = type_name(tp)

    def bad() -> ArgsError:
        return ArgsError(f"invalid value {raw!r} for '{key}': expected {expected}")

    if inner is Any:
        return raw
    if origin is typing.Literal:
        choices = typing.get_args(inner)
        for c in choices:
            if raw == c or str(raw) == str(c):
                return c
        raise ArgsError(
            f"invalid value {raw!r} for '{key}': accepted values are {', '.join(map(str, choices))}"
        )
    if isinstance(inner, type) and issubclass(inner, enum.Enum):
        for m in inner:
            if str(raw) in (m.value, m.name):
                return m
        raise ArgsError(
            f"invalid value {raw!r} for '{key}': accepted values are "
            + ", ".join(m.value for m in inner)
        )
    if origin in (list, tuple):
        args = [a for a in typing.get_args(inner) if a is not Ellipsis] or [str]
        if isinstance(raw, str):
            text = raw.strip()
            if text.startswith("[") and text.endswith("]") or text.startswith("(") and text.endswith(")"):
                text = text[1:-1]
            items: list[Any] = [s.strip() for s in text.split(",") if s.strip()]
        elif isinstance(raw, (list, tuple)):
            items = list(raw)
        else:
            raise bad()
        if origin is tuple and len(args) > 1:
            if len(items) != len(args):
                raise ArgsError(
                    f"invalid value {raw!r} for '{key}': expected {len(args)} comma-separated items"
                )
            return tuple(parse_value(key, v, a) for v, a in zip(items, args))
        values = [parse_value(key, v, args[0]) for v in items]
        return tuple(values) if origin is tuple else values
    if inner is bool:
        if isinstance(raw, bool):
            return raw
        text = str(raw).strip().lower()
        if text in _TRUE:
            return True
        if text in _FALSE:
            return False
        raise ArgsError(f"invalid value {raw!r} for '{key}': expected true or false")
    if inner is int:
        if isinstance(raw, bool):
            raise bad()
        if isinstance(raw, int):
            return raw
        try:
            text = str(raw).strip().replace("_", "")
            return int(float(text)) if ("e" in text.lower() and float(text).is_integer()) else int(text)
        except ValueError:
            raise bad() from None
    if inner is float:
        if isinstance(raw, bool):
            raise bad()
        try:
            value = float(raw)
        except (TypeError, ValueError):
            raise bad() from None
        if value != value:  # NaN
            raise ArgsError(f"invalid value {raw!r} for '{key}': expected a finite number")
        return value
    if inner is str:
        return str(raw)
    if inner is Path:
        return Path(str(raw)).expanduser()
    if _is_free_group(inner):
        # A free-form group (e.g. a LeRobot robot's own options): sub-keys kept as given, checked
        # later by whoever consumes them.
        if isinstance(raw, dict):
            return dict(raw)
        raise ArgsError(f"invalid value {raw!r} for '{key}': expected a group of sub-keys {key}.<name>")
    if _is_dataclass_type(inner):
        if isinstance(raw, dict):
            return from_dict(inner, raw, prefix=key + ".")
        raise ArgsError(f"invalid value {raw!r} for '{key}': expected a group of sub-keys {key}.<name>")
    raise ArgsError(f"'{key}' has an unsupported type {expected}")


# --------------------------------------------------------------------------- dataclass <-> keys


def flat_fields(cls: type, prefix: str = "") -> dict[str, tuple[Any, Any, str]]:
    """Every leaf key of a nested dataclass: {"a.b": (type, default, doc)}."""
    out: dict[str, tuple[Any, Any, str]] = {}
    hints = _hints(cls)
    docs = field_docs(cls)
    for f in dataclasses.fields(cls):
        if not f.init:
            continue
        tp = hints[f.name]
        inner, _ = _strip_optional(tp)
        if f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
            default = f.default_factory()  # type: ignore[misc]
        else:
            default = dataclasses.MISSING
        if _is_dataclass_type(inner):
            out.update(flat_fields(inner, prefix + f.name + "."))
        else:
            out[prefix + f.name] = (tp, default, docs.get(f.name, ""))
    return out


def _is_free_group(tp: Any) -> bool:
    """A dict-typed field: its sub-keys are free-form (e.g. a LeRobot robot's own options)."""
    inner, _ = _strip_optional(tp)
    return inner is dict or typing.get_origin(inner) is dict


def retired(cls: type, key: str) -> str | None:
    """The line for a key that `cls` or one of its sections declares moved or removed (a class attribute
    `RETIRED_KEYS = {"old_name": "is now section.new_name", ...}`, relative to that class), else None."""
    parts, node = key.split("."), cls
    for i, part in enumerate(parts):
        text = getattr(node, "RETIRED_KEYS", {}).get(".".join(parts[i:]))
        if text is not None:
            return f"option '{key}' {text}"
        hints = _hints(node) if _is_dataclass_type(node) else {}
        inner = _strip_optional(hints[part])[0] if part in hints else None
        if not _is_dataclass_type(inner):
            return None
        node = inner
    return None


def _unknown(key: str, known: list[str]) -> ArgsError:
    close = difflib.get_close_matches(key, known, n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(close)}?" if close else ""
    return ArgsError(f"unknown option '{key}'{hint} (see --help for the accepted keys)")


def nest(flat: dict[str, Any]) -> dict[str, Any]:
    """{"a.b": 1} -> {"a": {"b": 1}}."""
    tree: dict[str, Any] = {}
    for key, value in flat.items():
        node = tree
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ArgsError(f"option '{key}' conflicts with a value given for '{p}'")
        node[parts[-1]] = value
    return tree


def from_dict(cls: type[T], values: dict[str, Any], prefix: str = "") -> T:
    """Build a dataclass from a (nested) dict, validating every key and value."""
    if not isinstance(values, dict):
        raise ArgsError(f"expected a mapping for '{prefix.rstrip('.') or cls.__name__}', got {values!r}")
    hints = _hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    known = list(flat_fields(cls, prefix))
    kwargs: dict[str, Any] = {}
    for name, raw in values.items():
        key = prefix + name
        if name not in fields:
            moved = retired(cls, name)
            raise ArgsError(moved.replace(f"'{name}'", f"'{key}'", 1)) if moved else _unknown(key, known)
        tp = hints[name]
        inner, optional = _strip_optional(tp)
        if _is_dataclass_type(inner) and isinstance(raw, dict):
            kwargs[name] = from_dict(inner, raw, prefix=key + ".")
        else:
            kwargs[name] = parse_value(key, raw, tp)
    missing = [
        prefix + n
        for n, f in fields.items()
        if n not in kwargs
        and f.default is dataclasses.MISSING
        and f.default_factory is dataclasses.MISSING  # type: ignore[misc]
    ]
    if missing:
        raise ArgsError(f"missing required option(s): {', '.join(missing)}")
    try:
        return cls(**kwargs)
    except ArgsError:
        raise
    except (ValueError, TypeError) as e:
        raise ArgsError(f"invalid configuration{' for ' + prefix.rstrip('.') if prefix else ''}: {e}") from e


def to_dict(obj: Any) -> Any:
    """A dataclass instance as plain data (YAML/JSON-ready)."""
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_dict(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, (list, tuple)):
        return [to_dict(v) for v in obj]
    if isinstance(obj, dict):
        return {k: to_dict(v) for k, v in obj.items()}
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, enum.Enum):
        return obj.value
    return obj


# --------------------------------------------------------------------------- argv


def split_argv(argv: list[str]) -> dict[str, str]:
    """`--a.b=1`, `--a.b 1`, `a.b=1`, and `--flag` (= true) into {"a.b": "1"}."""
    out: dict[str, str] = {}
    i = 0
    while i < len(argv):
        tok = argv[i]
        if tok.startswith("--"):
            body = tok[2:]
            if "=" in body:
                key, value = body.split("=", 1)
            elif i + 1 < len(argv) and not argv[i + 1].startswith("--") and "=" not in argv[i + 1]:
                key, value = body, argv[i + 1]
                i += 1
            else:
                key, value = body, "true"
        elif "=" in tok and not tok.startswith("="):
            key, value = tok.split("=", 1)
        else:
            raise ArgsError(f"unexpected argument '{tok}': options are written key=value or --key=value")
        key = key.strip()
        if not key:
            raise ArgsError(f"empty option name in '{tok}'")
        if key in out:
            raise ArgsError(f"option '{key}' given twice")
        out[key] = value
        i += 1
    return out


def help_text(cls: type, prog: str, description: str = "") -> str:
    lines = [f"usage: {prog} [key=value | --key=value ...]", ""]
    if description:
        lines += [description.strip(), ""]
    lines.append("options:")
    for key, (tp, default, doc) in flat_fields(cls).items():
        dflt = "required" if default is dataclasses.MISSING else f"default: {to_dict(default)!r}"
        lines.append(f"  {key}  ({type_name(tp)}; {dflt})")
        if doc:
            lines += ["      " + l for l in textwrap.wrap(doc, 84)]
    return "\n".join(lines)


def parse_args(cls: type[T], argv: list[str], base: dict[str, Any] | None = None) -> T:
    """Parse argv into `cls`, on top of `base` (e.g. values from a YAML recipe)."""
    if any(a in ("-h", "--help", "help") for a in argv):
        raise HelpRequested(help_text(cls, "val"))
    flat = split_argv(argv)
    known = flat_fields(cls)
    groups = [k for k, (tp, _, _) in known.items() if _is_free_group(tp)]
    for key in flat:
        if key not in known and not any(key.startswith(g + ".") for g in groups):
            # A key may address a whole nested group given as YAML-ish: not supported on the CLI.
            moved = retired(cls, key)
            raise ArgsError(moved) if moved else _unknown(key, list(known))
    tree = nest(flat)
    if base:
        tree = _merge(base, tree)
    return from_dict(cls, tree)


def _merge(base: dict[str, Any], over: dict[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = v
    return out


def run_cli(
    cls: type[T],
    fn: Callable[[T], Any],
    argv: list[str] | None = None,
    prog: str | None = None,
    description: str = "",
    parse: Callable[[list[str]], T] | None = None,
) -> int:
    """Parse argv into `cls` (or with `parse`) and call `fn(cfg)`; user errors print one line, exit 2."""
    argv = sys.argv[1:] if argv is None else argv
    prog = prog or Path(sys.argv[0]).name
    try:
        if any(a in ("-h", "--help", "help") for a in argv):
            raise HelpRequested()
        cfg = parse(argv) if parse is not None else parse_args(cls, argv)
    except HelpRequested:
        print(help_text(cls, prog, description))
        return 0
    except UserError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    try:
        result = fn(cfg)
    except UserError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except OSError as e:  # a full disk, a folder without write permission...: one line naming the path
        from val_lerobot.errors import os_error

        print(f"{prog}: error: {os_error(e, e.filename)}", file=sys.stderr)
        return EXIT_USAGE
    return int(result) if isinstance(result, int) else 0
