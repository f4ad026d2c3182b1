"""`device=` through val-train and val-eval: resolved once before anything is written, every model and
replay buffer of every phase put on it, and a run goes on under another device setting."""

import json
import logging
import os
import sys

import pytest
import torch

from val_lerobot.cli.eval import main as val_eval
from val_lerobot.cli.train import main as val_train

needs_no_cuda = pytest.mark.skipif(torch.cuda.is_available(), reason="this machine has CUDA")


@needs_no_cuda
def test_cuda_without_cuda_is_one_line_before_the_run_dir(tmp_path, capsys):
    run_dir = tmp_path / "run"
    assert val_train(["recipe=smoke", f"run_dir={run_dir}", "device=cuda"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("val-train: error: device=cuda asks for a CUDA GPU, but this machine has no CUDA device")
    assert not run_dir.exists()
    assert val_eval([f"policy={tmp_path}/none", "device=cuda:1", f"out={tmp_path}/e.json"]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("val-eval: error: device=cuda:1 asks for a CUDA GPU")
    assert val_train(["recipe=smoke", f"run_dir={run_dir}", "device=tpu"]) == 2
    assert "device must be one of auto, cpu, cuda or cuda:N, got 'tpu'" in capsys.readouterr().err
    assert not run_dir.exists()


def test_the_device_reaches_every_model_and_buffer_of_every_phase(tmp_path, monkeypatch):
    """A sentinel device (cpu:0: a CPU, but not equal to torch.device("cpu")) stands for the resolved one:
    every policy built or loaded by a phase is moved to it, and every replay buffer is allocated on it."""
    from lerobot.policies.pretrained import PreTrainedPolicy

    import val_lerobot.recipes.runner as runner
    from val_lerobot.rl.replay_buffer import LatentReplayBuffer
    from val_lerobot.rl.relabel import TransitionSampler

    sentinel = torch.device("cpu", 0)
    monkeypatch.setattr("val_lerobot.policies.common.device.resolve_device", lambda spec, key="device": sentinel)
    moved: list[tuple[str, torch.device]] = []
    module_to = torch.nn.Module.to

    def spy_to(self, *args, **kwargs):
        caller = sys._getframe(1).f_code.co_filename  # the phases' own moves (not LeRobot's loader's, to config.device)
        if isinstance(self, PreTrainedPolicy) and args and f"val_lerobot{os.sep}recipes" in caller:
            moved.append((self.name, torch.device(args[0])))
        return module_to(self, *args, **kwargs)

    buffers: list[torch.device] = []
    buffer_init = LatentReplayBuffer.__init__

    def spy_buffer(self, *args, **kwargs):
        buffer_init(self, *args, **kwargs)
        buffers.append(self.device)

    samplers: list[torch.device] = []
    sampler_init = TransitionSampler.__init__

    def spy_sampler(self, *args, **kwargs):
        sampler_init(self, *args, **kwargs)
        samplers.append(self.device)

    monkeypatch.setattr(torch.nn.Module, "to", spy_to)
    monkeypatch.setattr(LatentReplayBuffer, "__init__", spy_buffer)
    monkeypatch.setattr(TransitionSampler, "__init__", spy_sampler)
    from val_lerobot.recipes.registry import load_recipe

    run_dir = tmp_path / "run"
    cfg = load_recipe(["recipe=smoke", f"run_dir={run_dir}", "online.eval_every=0", "online.env_steps=6",
                       "evaluate.other_scenes=0", "device=cpu"])
    seen_run_devices = []
    run_phases = runner._run_phases
    monkeypatch.setattr(runner, "_run_phases", lambda c, run: (seen_run_devices.append(run.device), run_phases(c, run))[1])
    runner.run_recipe(cfg)
    assert seen_run_devices == [sentinel]
    kinds = {name for name, _ in moved}
    assert {"val_vqvae", "val_pixelcnn", "val_awac"} <= kinds, moved
    assert all(d == sentinel for _, d in moved), moved
    assert len(buffers) == 2 and all(d == sentinel for d in buffers), buffers  # offline's and online's
    assert len(samplers) == 2 and all(d == sentinel for d in samplers), samplers
    # The models on disk hold CPU tensors, loadable with no device remapping.
    state = torch.load(run_dir / "online" / "checkpoint" / "state.pt", weights_only=True)
    tensors = [t for g in state["optimizer"]["optimizer"]["state"].values() for t in g.values() if torch.is_tensor(t)]
    assert tensors and all(t.device.type == "cpu" for t in tensors)


def test_a_run_goes_on_under_another_device_setting(tmp_path, capsys, caplog):
    """device is how a run runs, not what: a rerun with another device= continues (checkpoints are CPU
    tensors, loaded onto whatever device the rerun resolves)."""
    caplog.set_level(logging.INFO, logger="val_lerobot")
    run_dir = tmp_path / "run"
    common = ["recipe=smoke", f"run_dir={run_dir}", "skip=online,evaluate"]
    assert val_train([*common, "device=cpu", "offline.steps=2"]) == 0
    assert val_train([*common, "device=auto", "offline.steps=4"]) == 0
    log = (run_dir / "run.log").read_text()
    assert "device was cpu, now auto" in log
    assert "offline AWAC: resuming at update 2" in log
    assert json.loads((run_dir / "offline" / "DONE.json").read_text())["updates"] == 4
    capsys.readouterr()
