"""val-train: run a recipe (recipes/<name>.yaml) end to end, e.g. `val-train recipe=quickstart`;
`val-train push run_dir=<run> repo_id=<namespace/name>` puts the run's models on the Hub with model cards."""

from __future__ import annotations

import logging
import sys
from typing import TYPE_CHECKING

from val_lerobot.options import run_cli

if TYPE_CHECKING:
    from val_lerobot.recipes.config import RecipeConfig

# Only main() imports the recipe layer (torch, LeRobot: seconds): this module is imported again by every
# worker process val-train starts (multiprocessing re-runs the main module in each child), and there it
# must cost nothing.


def train(cfg: RecipeConfig) -> int:
    from val_lerobot.recipes.runner import run_recipe

    print(f"val-train: recipe {cfg.name}, run directory {cfg.run_dir}")
    summaries = run_recipe(cfg)
    from val_lerobot.recipes import distributed

    if not distributed.is_main():  # a rank > 0 under accelerate launch: rank 0 reports
        return 0
    for phase, summary in summaries.items():
        print(f"  {phase:<10} {summary.get('seconds', 0):>8.1f} s  {summary.get('model') or summary.get('root') or ''}")
    print(f"val-train: done; resolved config in {cfg.run_dir}/config.yaml")
    return 0


def push(cfg) -> int:
    from val_lerobot.recipes.push import push_run

    for phase, repo_id in push_run(cfg).items():
        print(f"  {phase:<10} -> {repo_id}")
    return 0


def main(argv: list[str] | None = None) -> int:
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s", stream=sys.stderr)
    argv = sys.argv[1:] if argv is None else argv
    if argv and argv[0] == "push":
        from val_lerobot.recipes.push import PushConfig

        return run_cli(PushConfig, push, argv[1:], prog="val-train push",
                       description="Push a finished run's models (one Hub model repo per phase, with a model card).")
    from val_lerobot.recipes.config import RecipeConfig
    from val_lerobot.recipes.registry import available_recipes, load_recipe

    doc = f"{__doc__}\nrecipes: {', '.join(available_recipes())}\nOptions below are the defaults before the recipe's YAML is applied."
    return run_cli(RecipeConfig, train, argv, prog="val-train", description=doc, parse=load_recipe)


if __name__ == "__main__":
    raise SystemExit(main())
