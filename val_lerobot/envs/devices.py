"""Build any installed LeRobot robot / teleoperator from its registered type and key=value options."""

from __future__ import annotations

import importlib
import logging
import pkgutil
from typing import Any

from val_lerobot.errors import ArgsError, UserError

log = logging.getLogger(__name__)


def import_device_plugins() -> None:
    """Register every robot/teleoperator config type: LeRobot's built-in ones and third-party plugins."""
    import lerobot.robots
    import lerobot.teleoperators
    from lerobot.utils.import_utils import register_third_party_plugins

    for package in (lerobot.robots, lerobot.teleoperators):
        for module in pkgutil.iter_modules(package.__path__):
            if module.ispkg:
                try:
                    importlib.import_module(f"{package.__name__}.{module.name}")
                except Exception as e:  # noqa: BLE001 - a device whose SDK is missing is simply not offered
                    log.debug("skipping %s.%s: %s", package.__name__, module.name, e)
    register_third_party_plugins()


def known_types(base: type) -> list[str]:
    return sorted(base.get_known_choices())


def _nested(options: dict[str, Any]) -> dict[str, Any]:
    tree: dict[str, Any] = {}
    for key, value in options.items():
        node = tree
        *parents, leaf = key.split(".")
        for p in parents:
            node = node.setdefault(p, {})
        node[leaf] = value
    return tree


def _yaml_value(raw: Any) -> Any:
    import yaml

    if not isinstance(raw, str):
        return raw  # already typed (from a YAML file)

    try:
        return yaml.safe_load(raw)
    except yaml.YAMLError:
        return raw


def build_device_config(base: type, group: str, type_name: str, options: dict[str, str]) -> Any:
    """`base` (RobotConfig or TeleoperatorConfig) subclass registered as `type_name`, with `options`.

    Values are read as YAML scalars/lists (`3`, `true`, `[1, 2]`, `{a: 1}`) and decoded by draccus
    into the config class, as `lerobot-record --robot.<key>=<value>` does. (draccus.parse itself
    would build help text for every registered class, ~10 s here.)
    """
    import draccus
    from draccus.utils import DecodingError, ParsingError

    choices = known_types(base)
    if type_name not in choices:
        raise ArgsError(f"unknown {group}.type {type_name!r}; installed types: {', '.join(choices)}")
    cls = base.get_choice_class(type_name)
    try:
        try:
            return draccus.decode(cls, _nested({k: _yaml_value(v) for k, v in options.items()}))
        except DecodingError:
            return draccus.decode(cls, _nested(dict(options)))  # a string field given e.g. "123"
    except DecodingError as e:
        raise ArgsError(f"invalid {group} option for {group}.type={type_name}: {e}") from None
    except ParsingError as e:  # the config's own validation (__post_init__) refused a value
        cause = e.__cause__ or e
        raise ArgsError(f"invalid {group} option for {group}.type={type_name}: {cause}") from None


def typed_options(tree: dict[str, Any]) -> dict[str, Any]:
    """Nested options with every string leaf read as a YAML scalar (`"64"` -> 64, `"true"` -> True)."""
    return {k: typed_options(v) if isinstance(v, dict) else _yaml_value(v) for k, v in tree.items()}


def _load_plugins(*option_sets: dict[str, Any]) -> None:
    for options in option_sets:
        package = options.pop("discover_packages_path", None)
        if package:
            from lerobot.configs.parser import PluginLoadError, load_plugin

            try:
                load_plugin(package)
            except PluginLoadError as e:
                raise ArgsError(f"cannot import plugin package {package!r}: {e}") from None


def robot_config(robot_type: str, robot_options: dict[str, Any]):
    """The RobotConfig of a registered type with key=value (or nested YAML) options: a typo or a bad
    value is an ArgsError here, before anything connects."""
    from lerobot.robots import RobotConfig

    import val_lerobot.robots  # noqa: F401  (registers ours)

    options = typed_options(robot_options)
    if robot_type not in known_types(RobotConfig):
        import_device_plugins()
    _load_plugins(options)
    return build_device_config(RobotConfig, "robot", robot_type, options)


def make_robot(robot_type: str, robot_options: dict[str, Any]):
    """A LeRobot robot of a registered type with key=value (or nested YAML) options, not connected."""
    from lerobot.robots import make_robot_from_config

    robot_cfg = robot_config(robot_type, robot_options)
    try:
        return make_robot_from_config(robot_cfg)
    except (ImportError, ValueError, TypeError) as e:
        raise UserError(f"cannot build robot {robot_type!r}: {e}") from e


def make_devices(robot_type: str, robot_options: dict[str, str], teleop_type: str, teleop_options: dict[str, str]):
    """(robot, teleoperator), built but not connected."""
    from lerobot.robots import RobotConfig, make_robot_from_config
    from lerobot.teleoperators import TeleoperatorConfig, make_teleoperator_from_config

    import val_lerobot.robots  # noqa: F401  (registers ours)
    import val_lerobot.teleoperators  # noqa: F401

    if robot_type not in known_types(RobotConfig) or teleop_type not in known_types(TeleoperatorConfig):
        import_device_plugins()  # ~4 s: only when a type is not one of ours
    _load_plugins(robot_options, teleop_options)
    robot_cfg = build_device_config(RobotConfig, "robot", robot_type, robot_options)
    teleop_cfg = build_device_config(TeleoperatorConfig, "teleop", teleop_type, teleop_options)
    try:
        robot = make_robot_from_config(robot_cfg)
        teleop = make_teleoperator_from_config(teleop_cfg)
    except (ImportError, ValueError, TypeError) as e:
        raise UserError(f"cannot build robot {robot_type!r} / teleoperator {teleop_type!r}: {e}") from e
    return robot, teleop


def split_device_options(argv: list[str], groups: tuple[str, ...] = ("robot", "teleop")) -> tuple[list[str], dict[str, dict[str, str]]]:
    """Pull `<group>.<key>=value` options (all but `<group>.type`) out of argv for the device builders."""
    rest: list[str] = []
    options: dict[str, dict[str, str]] = {g: {} for g in groups}
    i = 0
    while i < len(argv):
        tok = argv[i]
        body = tok[2:] if tok.startswith("--") else tok
        key, sep, value = body.partition("=")
        group, dot, sub = key.partition(".")
        if dot and group in groups and sub != "type":
            if not sep:  # `--robot.key value`
                if i + 1 >= len(argv):
                    raise ArgsError(f"option '{key}' needs a value")
                value = argv[i + 1]
                i += 1
            if sub in options[group]:
                raise ArgsError(f"option '{key}' given twice")
            options[group][sub] = value
        else:
            rest.append(tok)
        i += 1
    return rest, options
