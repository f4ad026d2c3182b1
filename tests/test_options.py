from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import pytest

from val_lerobot.options import help_text, parse_args, run_cli, split_argv
from val_lerobot.errors import ArgsError, UserError


@dataclass
class Inner:
    lr: float = 1e-3
    """Learning rate."""
    layers: list[int] = field(default_factory=lambda: [256, 256])
    """Hidden sizes."""


@dataclass
class Cfg:
    name: str = "x"
    """A name."""
    steps: int = 10
    """How many steps."""
    mode: Literal["fast", "slow"] = "fast"
    """Speed."""
    video: bool = False
    """Store video."""
    root: Path | None = None
    """Output folder."""
    opt: Inner = field(default_factory=Inner)
    """Optimizer."""


def test_bare_and_dashed_forms_agree():
    a = parse_args(Cfg, ["steps=5", "opt.lr=0.1", "mode=slow", "video=true", "opt.layers=1,2,3"])
    b = parse_args(Cfg, ["--steps=5", "--opt.lr", "0.1", "--mode=slow", "--video", "--opt.layers=[1,2,3]"])
    assert a == b
    assert a.steps == 5 and a.opt.lr == 0.1 and a.mode == "slow" and a.video is True
    assert a.opt.layers == [1, 2, 3] and a.opt == Inner(0.1, [1, 2, 3])


def test_defaults_and_optional_path():
    c = parse_args(Cfg, ["root=/tmp/r"])
    assert c.root == Path("/tmp/r") and c.steps == 10 and c.opt == Inner()
    assert parse_args(Cfg, ["root=none"]).root is None


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["stpes=3"], "unknown option 'stpes'; did you mean steps"),
        (["opt.lrr=3"], "unknown option 'opt.lrr'"),
        (["steps=three"], "invalid value 'three' for 'steps': expected int"),
        (["mode=medium"], "accepted values are fast, slow"),
        (["video=maybe"], "expected true or false"),
        (["opt.lr=nan"], "finite"),
        (["steps=1", "steps=2"], "given twice"),
        (["loose"], "unexpected argument 'loose'"),
    ],
)
def test_bad_options_name_the_key(argv, needle):
    with pytest.raises(ArgsError, match=None) as e:
        parse_args(Cfg, argv)
    assert needle in str(e.value)


def test_split_argv_flag_without_value():
    assert split_argv(["--video", "--steps=3"]) == {"video": "true", "steps": "3"}


def test_help_lists_every_key_with_doc():
    text = help_text(Cfg, "prog")
    for key in ["name", "steps", "mode", "video", "root", "opt.lr", "opt.layers"]:
        assert f"  {key}  (" in text
    assert "Learning rate." in text and "{fast,slow}" in text


def test_run_cli_exit_codes(capsys):
    seen = []
    assert run_cli(Cfg, seen.append, ["steps=3"], prog="p") == 0 and seen[0].steps == 3
    assert run_cli(Cfg, seen.append, ["bogus=1"], prog="p") == 2
    err = capsys.readouterr().err
    assert err.startswith("p: error: unknown option 'bogus'") and err.count("\n") == 1

    def fails(cfg):
        raise UserError("dataset /x already exists")

    assert run_cli(Cfg, fails, [], prog="p") == 2
    assert "dataset /x already exists" in capsys.readouterr().err
    assert run_cli(Cfg, seen.append, ["--help"], prog="p") == 0
    assert "usage: p" in capsys.readouterr().out


@dataclass
class Section:
    new: float = 1.0
    """The new home."""

    RETIRED_KEYS = {"old": "is now sec.new", "gone": "was removed"}


@dataclass
class WithRetired:
    sec: Section = field(default_factory=Section)
    """A section that renamed a key."""


def test_a_retired_key_names_its_new_home_on_the_command_line_and_in_a_base():
    with pytest.raises(ArgsError, match=r"^option 'sec\.old' is now sec\.new$"):
        parse_args(WithRetired, ["sec.old=2"])
    with pytest.raises(ArgsError, match=r"^option 'sec\.gone' was removed$"):
        parse_args(WithRetired, [], base={"sec": {"gone": 1}})  # e.g. a recipe YAML
    with pytest.raises(ArgsError, match="unknown option 'sec.nwe'; did you mean sec.new"):
        parse_args(WithRetired, ["sec.nwe=2"])  # any other key: the did-you-mean, as before
    assert parse_args(WithRetired, ["sec.new=2"]).sec.new == 2.0
