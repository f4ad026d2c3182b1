"""Suite-wide test settings: no network, headless rendering, a private HF cache.

These are set before any test module imports huggingface_hub or mujoco (both read their
environment at import time). Tests that talk to the local Hub server run the product's CLIs
in a subprocess with HF_ENDPOINT pointing at it and HF_HUB_OFFLINE=0.
"""

import os
import tempfile

import pytest

os.environ["HF_HUB_OFFLINE"] = "1"  # an accidental Hub call fails fast instead of hanging
os.environ["WANDB_MODE"] = "offline"  # no W&B run ever leaves the machine
os.environ["WANDB_ERROR_REPORTING"] = "false"  # nor wandb's crash reports
os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("HF_HOME", tempfile.mkdtemp(prefix="val_lerobot_test_hf_"))
os.environ.setdefault("HF_HUB_DISABLE_TELEMETRY", "1")
os.environ.setdefault("WANDB_MODE", "disabled")
os.environ.setdefault("TOKENIZERS_PARALLELISM", "false")

# The slowest tests first (measured with --durations), the rest in file order. pytest-xdist hands each worker
# its next test as it frees up, so starting the long ones first lets the two workers end together; a long test
# handed out last would leave the other worker idle while it runs. Only the order changes: every test still
# runs, and each builds or copies what it needs.
SLOWEST_FIRST = (
    "tests/recipes/test_smoke_recipe.py::test_smoke_recipe_end_to_end",
    "tests/recipes/test_kill_every_phase.py::",
    "tests/recipes/test_real_recipe.py::test_offline_then_online_on_the_bridge_robot",
    "tests/recipes/test_kill_resume.py::test_sigkill_twice_then_rerun_equals_uninterrupted",
    "tests/recipes/test_accelerate_recipe.py::",
    "tests/cli/test_collect.py::test_interrupted_collection_opens_and_resumes_to_the_same_dataset",
    "tests/hub/test_push_pull.py::test_push_pull_round_trip_is_byte_identical_and_loads_same_frames",
    "tests/recipes/test_kill_resume.py::test_parallel_rollout_workers_resume_exactly",
    "tests/policies/test_accelerate.py::test_two_cpu_processes_train_val_vqvae_under_accelerate",
    "tests/cli/test_record.py::test_sigkill_mid_episode_loses_only_that_episode_and_resume_recovers",
    "tests/policies/test_lerobot_train.py::",
    "tests/recipes/test_continue_run.py::",
    "tests/robots/sawyer/test_sawyer_cli.py::test_lerobot_record_with_the_robot_type",
    "tests/sim/test_lerobot_env.py::test_lerobot_eval_runs_a_copied_awac_policy_on_held_out_scenes",
    "tests/recipes/test_real_recipe.py::test_operator_stop_then_the_same_command_resumes",
    "tests/recipes/test_smoke_recipe.py::test_ccrig_baseline_runs_every_phase_on_cvae_latents",
    "tests/datasets/test_collect.py::test_lerobot_dataset_viz_saves_a_recording_headless",
    "tests/recipes/test_run_dir.py::test_a_second_process_in_a_run_dir_in_use_is_refused",
    "tests/recipes/test_push.py::test_push_puts_each_finished_model_on_the_hub_with_a_card",
    "tests/datasets/test_dataset_lock.py::",
    "tests/test_plugins.py::test_lerobot_discovers_every_plugin_type_by_distribution_name",
    "tests/policies/test_self_contained.py::test_a_policy_pulled_from_the_hub_acts",
    "tests/recipes/test_real_recipe.py::test_real_recipe_failures_are_clear",
    "tests/robots/sawyer/test_sawyer_cli.py::test_ctrl_c_stops_the_arm",
    "tests/recipes/test_smoke_recipe.py::test_quickstart_recipe_in_reduced_form",
)


def pytest_collection_modifyitems(config, items):
    def rank(item):
        for i, prefix in enumerate(SLOWEST_FIRST):
            if item.nodeid.startswith(prefix):
                return i
        return len(SLOWEST_FIRST)

    items[:] = sorted(items, key=rank)  # stable: the same order on every worker, file order within a rank


def _worker_preload(relpath: str) -> list[str]:
    """`WORKER_PRELOAD` of a module of the package, read from its source: importing rl/practice.py here would
    cost every pytest run, even of one light test file, seconds of torch and LeRobot."""
    import ast
    from pathlib import Path

    import val_lerobot

    tree = ast.parse((Path(val_lerobot.__file__).parent / relpath).read_text())
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "WORKER_PRELOAD" for t in node.targets):
            return list(ast.literal_eval(node.value))
    raise AssertionError(f"no WORKER_PRELOAD in {relpath}")


@pytest.fixture(scope="session", autouse=True)
def _forkserver_with_every_worker_module():
    """Start this test process's forkserver with what its children import: both kinds of worker pool
    (collection's, practice's) and the val-train and val-record CLIs that the kill tests fork
    (val_lerobot/testing/forked_cli.py). A process has one forkserver, and it keeps the preload of whoever
    started it: left to the first collection, practice workers would import torch and LeRobot themselves,
    ~8 s each. The server imports them in the background, so a run of a few light tests does not wait for
    it. Only start-up time changes, never what a child does."""
    import multiprocessing as mp
    from multiprocessing import forkserver

    modules = [*_worker_preload("datasets/collect.py"), *_worker_preload("rl/practice.py"),
               "val_lerobot.cli.train", "val_lerobot.cli.record"]
    mp.get_context("forkserver").set_forkserver_preload(modules)
    forkserver.ensure_running()
    yield
