"""val-eval: success of a policy on expert goal images in held-out scenes (`val-eval policy=...`),
representation and affordance metrics (`val-eval affordance ...`), or how visible each task's effect is
(`val-eval visibility ...`)."""

from __future__ import annotations

import logging
import sys

from val_lerobot.options import run_cli
from val_lerobot.eval.policy_eval import PolicyEvalConfig, evaluate_policy


def _run(cfg: PolicyEvalConfig) -> int:
    report = evaluate_policy(cfg)
    for task, s in report["summary"].items():
        if task == "mean":
            print(f"{'mean':<16} {s['success_rate']:6.1%}")
        else:
            lo, hi = s["ci95"]
            stopped = f", {s['stopped']} stopped at the goal by the agent" if "stopped" in s else ""
            print(f"{task:<16} {s['success_rate']:6.1%}  ({s['successes']}/{s['episodes']}, 95% CI {lo:.0%}-{hi:.0%}{stopped})")
    print(f"results: {cfg.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(name)s: %(message)s")
    if argv and argv[0] == "affordance":
        from val_lerobot.cli.eval_affordance import main as affordance_main

        return affordance_main(argv[1:])
    if argv and argv[0] == "visibility":
        from val_lerobot.cli.eval_visibility import main as visibility_main

        return visibility_main(argv[1:])
    return run_cli(PolicyEvalConfig, _run, argv, prog="val-eval", description=__doc__ or "")


if __name__ == "__main__":
    raise SystemExit(main())
