"""A recipe may start from another (`extends: NAME`): its keys override that one's, section by section."""

import pytest

from val_lerobot.errors import ArgsError
from val_lerobot.recipes import registry


@pytest.fixture
def recipes(tmp_path, monkeypatch):
    monkeypatch.setattr(registry, "RECIPE_DIRS", (tmp_path,))

    def write(name: str, text: str) -> None:
        (tmp_path / f"{name}.yaml").write_text(text)

    return write


def test_a_child_recipe_overrides_its_parent_key_by_key(recipes):
    recipes("base", "data:\n  num_episodes: 7\n  workers: 1\nonline:\n  scene_seeds: [1000001, 1000002]\n  env_steps: 40\n")
    recipes("child", "extends: base\ndata:\n  num_episodes: 9\nonline:\n  scene_seeds: [1000003]\n")
    cfg = registry.load_recipe(["recipe=child"])
    assert cfg.name == "child"
    assert (cfg.data.num_episodes, cfg.data.workers) == (9, 1)  # a mapping merges...
    assert cfg.online.scene_seeds == [1000003] and cfg.online.env_steps == 40  # ...a list is replaced
    assert registry.load_recipe(["recipe=child", "data.workers=2"]).data.workers == 2  # the command line on top


def test_a_cycle_or_a_bad_parent_is_one_clear_error(recipes):
    recipes("a", "extends: b\n")
    recipes("b", "extends: a\n")
    with pytest.raises(ArgsError, match="extends itself"):
        registry.load_recipe(["recipe=a"])
    recipes("c", "extends: [a, b]\n")
    with pytest.raises(ArgsError, match="must name one recipe"):
        registry.load_recipe(["recipe=c"])
    recipes("d", "extends: nowhere\n")
    with pytest.raises(ArgsError, match="unknown recipe 'nowhere'"):
        registry.load_recipe(["recipe=d"])


def test_the_shipped_arms_share_the_products_settings():
    val = registry.load_recipe(["recipe=offline_then_online"])
    for name in ("offline_only", "online_scratch", "ccrig", "prior_only", "paper"):
        cfg = registry.load_recipe([f"recipe={name}"])
        assert (cfg.data, cfg.represent.steps, cfg.afford.steps, cfg.offline.steps, cfg.online.env_steps, cfg.evaluate) == \
            (val.data, val.represent.steps, val.afford.steps, val.offline.steps, val.online.env_steps, val.evaluate), name
