"""The recipe: every option of a `val-train` run, as typed dataclasses with a docstring per field.

A recipe YAML under `recipes/` fills some of these; `key.sub=value` overrides on the command line
fill more; the fully resolved result is written to `<run_dir>/config.yaml`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, Literal

from val_lerobot.errors import ArgsError
from val_lerobot.eval.goals import GoalFrame
from val_lerobot.policies.awac.knobs import AWACKnobs, PracticeKnobs
from val_lerobot.rl.relabel import RelabelConfig
from val_lerobot.rl.reward import RewardConfig

PHASES = ("collect", "represent", "afford", "offline", "online", "evaluate")
"""The phases of a recipe, in the order they run."""


def _at_least(key: str, value: float, low: float, what: str = "") -> None:
    """ArgsError unless `value` is a finite number >= low."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value < low:
        raise ArgsError(f"{key} must be a finite number >= {low:g}{f' ({what})' if what else ''}, got {value}")


def _positive(key: str, value: float, what: str = "") -> None:
    """ArgsError unless `value` is a finite number > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or not value > 0:
        raise ArgsError(f"{key} must be a finite number > 0{f' ({what})' if what else ''}, got {value}")


@dataclass
class DataConfig:
    """Prior data: an existing LeRobot dataset, or one collected by the recipe."""

    root: Path | None = None
    """Folder of an existing LeRobot v3.0 dataset; default: <run_dir>/prior (collected when missing)."""
    repo_id: str | None = None
    """Hub repo id of a dataset to pull into root when root is missing."""
    num_episodes: int = 1000
    """Play trajectories to collect when the recipe collects (paper sim: 8,000)."""
    workers: int = 2
    """Worker processes for collection and online rollouts."""
    image_size: int = 48
    """Camera image size in pixels (the paper's 48)."""
    max_steps: int = 75
    """Control steps per collected episode at most (play episodes are 50-75 steps)."""
    policy: str = "play"
    """Behaviour that collects the prior data: play, expert:<task> or random (see val-collect)."""

    def __post_init__(self) -> None:
        if self.num_episodes < 1:
            raise ArgsError(f"data.num_episodes must be >= 1, got {self.num_episodes}")
        if self.workers < 1:
            raise ArgsError(f"data.workers must be >= 1, got {self.workers}")
        if not 8 <= self.image_size <= 1024:
            raise ArgsError(f"data.image_size must be in 8..1024 pixels, got {self.image_size}")
        _at_least("data.max_steps", self.max_steps, 1)


@dataclass
class TrainConfig:
    """A supervised training phase (VQ-VAE, PixelCNN, CVAE)."""

    path: str | None = None
    """Use this pretrained model (a folder or a Hub repo id) and skip training."""
    steps: int = 10_000
    """Gradient steps."""
    batch_size: int = 128
    """Samples per step."""
    lr: float = 1e-3
    """Adam learning rate."""
    bf16: bool = True
    """Train under bfloat16 autocast where bf16 is native (2-4x faster there); a CPU without it runs fp32
    (policies/common/precision.py, docs/benchmarks.md "Precision")."""

    def __post_init__(self) -> None:
        if self.steps < 0:
            raise ArgsError(f"steps must be >= 0, got {self.steps}")
        if self.batch_size < 1:
            raise ArgsError(f"batch_size must be >= 1, got {self.batch_size}")
        _positive("lr", self.lr, "Adam's learning rate")


@dataclass
class RepresentConfig(TrainConfig):
    """Phase 1: the image representation z = phi(s)."""

    model: Literal["vqvae", "ccvae"] = "vqvae"
    """VQ-VAE (VAL) or the context-conditioned VAE (the CCRIG baseline)."""
    first_channels: int = 64
    """VQ-VAE channels of the first conv (paper: 64; smaller only for smoke tests)."""
    hidden_channels: int = 128
    """VQ-VAE hidden channels (paper: 128; smaller only for smoke tests)."""
    bf16: bool | None = None
    """Train under bfloat16 autocast where bf16 is native. Unset: bf16 for the VQ-VAE (2-3x faster, learns
    as well), fp32 for the CVAE, whose CCRIG policies fall from 28 to 12 of 50 drawer goals when it is
    trained under bf16 (lab/notes/headline-history.md, 2026-12-19). Resolved when the config is built."""

    def __post_init__(self) -> None:
        super().__post_init__()
        _at_least("represent.first_channels", self.first_channels, 1)
        _at_least("represent.hidden_channels", self.hidden_channels, 1)
        if self.bf16 is None:
            self.bf16 = self.model == "vqvae"


@dataclass
class AffordConfig(TrainConfig):
    """Phase 2: the affordance model p(z_t | z_0)."""

    model: Literal["pixelcnn", "ccvae", "none"] = "pixelcnn"
    """Conditional PixelCNN (VAL), the CVAE's own prior (CCRIG), or none: no affordance model, so offline
    relabelling uses hindsight future goals in place of affordance samples; the online phase needs one."""
    lr: float = 3e-4
    """Adam learning rate (paper: 3e-4)."""
    batch_size: int = 32
    """Pairs (z_0, z_t) per step (paper: 32)."""
    temperature: float = 1.0
    """Softmax temperature when sampling goals, offline and online; it also applies to a model from
    afford.path, whatever default that checkpoint was saved with."""
    channels: int = 144
    """PixelCNN channels (paper: 144; smaller only for smoke tests)."""
    num_layers: int = 15
    """PixelCNN gated layers (paper: 15; fewer only for smoke tests)."""
    conditioning: Literal["global", "spatial"] = "global"
    """How z_0 enters every PixelCNN layer: 'global' = a Linear(720, 2C) bias at every position (the
    paper); 'spatial' = a 1x1 conv of z_0's code grid, a bias per position (docs/paper_deviations.md)."""
    targets: Literal["all", "rest"] = "all"
    """Which frames x_t of the pairs (x_0, x_t) the PixelCNN learns to imagine: all of them (the paper's), or
    rest frames, those after which the latent moves least (the lowest afford.rest_quantile of the prior's
    consecutive-frame steps): where play's moves end, the states a goal-conditioned policy learns to reach."""
    rest_quantile: float = 0.2
    """With afford.targets=rest: the fraction of prior frames that count as rest frames."""
    val_episodes: int = 0
    """The last N prior episodes are held out of the PixelCNN's training (the other phases still use them),
    and the NLL of their (z_0, z_t) pairs in bits per code is logged at every checkpoint and at the end:
    val_nll_bits_per_code in afford/metrics.jsonl and DONE.json. It shows how well the model generalises
    to scenes it did not see (each prior episode is its own scene). 0: train on every episode."""

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.val_episodes < 0:
            raise ArgsError(f"afford.val_episodes must be >= 0 (0: no held-out episodes), got {self.val_episodes}")
        _positive("afford.temperature", self.temperature, "the softmax temperature of goal sampling")
        _at_least("afford.channels", self.channels, 1)
        _at_least("afford.num_layers", self.num_layers, 1)
        if not 0.0 < self.rest_quantile <= 1.0:
            raise ArgsError(f"afford.rest_quantile must be in (0, 1] (the fraction of frames that are rest frames), "
                            f"got {self.rest_quantile}")


@dataclass
class OfflineConfig:
    """Phase 3: AWAC on the prior data with relabelling."""

    path: str | None = None
    """Start from this pretrained AWAC policy (a folder or a Hub repo id) and skip the phase."""
    steps: int = 25_000
    """Gradient updates (paper: 25,000)."""
    batch_size: int = 1024
    """Transitions per update (paper: 1024)."""
    reward: RewardConfig = field(default_factory=lambda: RewardConfig(epsilon=3.5))
    """The sparse latent reward, offline and online: reward.epsilon, the threshold on ||z' - z_g||_2 (authors'
    runs: 3.5-4.0; unused when epsilon_scale > 0), and reward.terminate_on_goal."""
    epsilon_scale: float = 0.0
    """> 0: calibrate eps to the latent instead, eps = this x the median ||z_{t+1} - z_t|| of the prior
    data's consecutive frames (measured on the run's latent; offline and online use it, both DONE.json record it)."""
    relabel: RelabelConfig = field(default_factory=RelabelConfig)
    """Where each batch's goals come from, offline and online: fractions relabel.keep (the rollout's own goal),
    relabel.future (hindsight), relabel.affordance (the affordance model's), relabel.rollout (any stored
    frame), summing to 1 (paper text: 0.2, 0.4, 0.4, 0). Offline without an affordance model, its share
    goes to future."""
    policy: AWACKnobs = field(default_factory=AWACKnobs)
    """The AWAC policy trained (policies/awac/knobs.py): policy.beta, policy.critic, policy.bf16; online
    practice starts from it, changed only where online.policy.* says."""

    RETIRED_KEYS: ClassVar[dict[str, str]] = {
        "epsilon": "is now offline.reward.epsilon",
        "keep": "is now offline.relabel.keep",
        "future": "is now offline.relabel.future",
        "affordance": "is now offline.relabel.affordance",
        "rollout": "is now offline.relabel.rollout",
        "beta": "is now offline.policy.beta",
        "critic": "is now offline.policy.critic",
        "bf16": "is now offline.policy.bf16",
        "n_step": "was removed: the learner's Bellman targets are one-step (n-step measured worse, docs/findings.md)",
        "policy_avg_tau": "was removed: the recipe's policy acts with its trained weights (policy.policy_avg_tau "
                          "of the val_awac plugin remains)",
        "trunk": "was removed: the recipe's policy reads (z, z_g) with the paper's MLP (policy.trunk of the "
                 "val_awac plugin remains)",
    }
    """Keys of this section that moved or went, with the one line a user who gives one reads."""

    def __post_init__(self) -> None:
        _at_least("offline.steps", self.steps, 0, "gradient updates")
        _at_least("offline.batch_size", self.batch_size, 1)
        _positive("offline.reward.epsilon", self.reward.epsilon, "the reward's latent-distance threshold")
        _at_least("offline.epsilon_scale", self.epsilon_scale, 0, "x the median latent step; 0: offline.reward.epsilon")
        # relabel.* and policy.*: RelabelConfig's and AWACKnobs' own checks, one line naming the section


@dataclass
class OnlineConfig:
    """Phase 4: practise in new scenes with goals from the affordance model."""

    env_steps: int = 10_000
    """Environment steps of practice (paper sim: up to 150k; see docs/benchmarks.md for budgets)."""
    scene_seeds: list[int] = field(default_factory=lambda: [1_000_000])
    """Held-out scenes to practise in (a run is dropped into these, as in the paper)."""
    episode_steps: int = 65
    """Control steps per online episode (authors' code: 65)."""
    updates_per_env_step: float = 1.0
    """Gradient updates per collected transition (paper: 1; 0.25 is 2.5x faster and learns less, docs/findings.md)."""
    goal_pool: int = 256
    """Affordance goals presampled per scene and drawn from during practice (code: 5,000)."""
    prior_in_buffer: bool = True
    """Seed the replay buffer with the prior data (VAL); false for the online-from-scratch baseline."""
    practice_share: float = 0.0
    """Fraction of each practice update's batch drawn from the practice episodes, the rest uniformly from the
    whole buffer; 0: uniform over the buffer, prior data included (the paper's), where 1,500 practice steps
    beside 4,000 prior trajectories are 0.6% of a batch."""
    workers: int = 1
    """Sim env worker processes for online rollouts: a round of `workers` episodes runs at once with the
    same policy weights, then the round's updates; 1 = rollouts in this process (always on a real robot)."""
    eval_every: int = 0
    """Sim only: every this many env steps (and before the first and after the last episode), the
    current policy's success on the practised scenes' expert goals goes to online/curve.jsonl, the
    learning curve of the report; 0 = off."""
    eval_episodes_per_task: int = 5
    """Episodes per task of each learning-curve point (the first goals of evaluate's practised set)."""
    policy: PracticeKnobs = field(default_factory=PracticeKnobs)
    """What practice changes in the policy it starts from (policies/awac/knobs.py): policy.beta and policy.critic
    (unset: the offline policy's), policy.exploration_scale."""
    stop_at_goal: float = 0.0
    """> 0: a practice episode ends at its first frame within this x eps of its goal's latent (the agent's
    own judgement, as evaluate.stop_at_goal); 0: every episode runs episode_steps (the paper's)."""
    missed_goals: Literal["keep", "hindsight", "drop"] = "keep"
    """What the replay buffer does with a practice episode none of whose frames came within eps of its goal:
    keep (the paper's): stored with its goal, which the "keep" relabelling then pairs with the actions that
    missed it; hindsight: stored without it, so its "keep" rows take future goals as prior data's do; drop:
    not stored (it is still written to the online dataset). Episodes that reached their goal are stored as
    with keep in every mode."""
    learn_from_practice: bool = True
    """false: practice episodes are run and written to the online dataset but never enter the replay
    buffer, so the same number of updates sees the prior data alone: the control that tells "practice
    helped" from "more training helped" (recipes/prior_only.yaml)."""

    RETIRED_KEYS: ClassVar[dict[str, str]] = {
        "beta": "is now online.policy.beta",
        "critic": "is now online.policy.critic",
        "exploration_scale": "is now online.policy.exploration_scale",
        "online_fraction": "is now online.practice_share",
        "policy_lr": "was removed: practice keeps the offline policy's learning rate",
    }
    """Keys of this section that moved or went, with the one line a user who gives one reads."""

    def __post_init__(self) -> None:
        _at_least("online.env_steps", self.env_steps, 0, "environment steps of practice")
        _at_least("online.episode_steps", self.episode_steps, 1)
        _at_least("online.updates_per_env_step", self.updates_per_env_step, 0)
        _at_least("online.goal_pool", self.goal_pool, 1)
        if not 0.0 <= self.practice_share <= 1.0:
            raise ArgsError(f"online.practice_share must be in [0, 1] (the fraction of a batch from practice), "
                            f"got {self.practice_share}")
        _at_least("online.workers", self.workers, 1)
        _at_least("online.eval_every", self.eval_every, 0, "0: no learning curve")
        _at_least("online.eval_episodes_per_task", self.eval_episodes_per_task, 1)
        if not self.scene_seeds:
            raise ArgsError("online.scene_seeds must name at least one scene to practise in")
        if not self.stop_at_goal >= 0:
            raise ArgsError(f"online.stop_at_goal must be >= 0 (x eps; 0: fixed-length episodes), got {self.stop_at_goal}")
        # policy.*: PracticeKnobs' own checks, one line naming online.policy


@dataclass
class EvaluateConfig:
    """Phase 5: success on expert goal images, judged by the simulator's predicates."""

    episodes_per_task: int = 50
    """Evaluation episodes per task in each evaluation scene that affords it (>= 50 for reported numbers)."""
    scene_seeds: list[int] = field(default_factory=list)
    """Scenes to evaluate in; default: the online scenes, plus as many other held-out scenes."""
    other_scenes: int = 5
    """Held-out scenes never practised in, reported separately (generalization vs practice); in the
    sim with `tasks` named, the first (from a seed-dependent start) that afford every one of them."""
    tasks: list[str] = field(default_factory=list)
    """Tasks to evaluate; default: every task the scenes afford."""
    episode_steps: int = 65
    """Control steps the policy gets per evaluation episode."""
    goal_frame: GoalFrame = "at_object"
    """sim: where the expert's hand is in the goal image: left where the task put it (the paper's
    goals), or returned home, so the goal shows only the task's effect (eval/goals.py)."""
    goal_noise: float = 0.1
    """sim: std of the noise on the expert's actions that make the goal images (action units, as play's),
    so that repeated goals of a scene are distinct outcomes; 0: one image per (scene, task)."""
    goal_images: Path | None = None
    """env=real: a dataset recorded with `val-record goal_image=true`; its goals/ images are the
    evaluation goals and the operator judges success (there is no simulator predicate)."""
    repeats: int = 1
    """env=real: episodes per captured goal image."""
    stop_at_goal: float = 0.0
    """> 0: the agent's own stop, the first frame whose latent is within this x eps (the reward's) of the
    goal image's, as a robot that sees it has arrived would stop, is scored too. In the sim the episode
    still runs episode_steps, and the simulator's predicate is reported at the horizon (the paper's
    metric, `success_rate`) and at that stop (`success_rate_at_stop`); on a robot the episode ends there.
    0: the horizon only."""
    checkpoints: list[str] = field(default_factory=lambda: ["offline", "online"])
    """Which of the run's policies to evaluate (those its phases produced)."""

    def __post_init__(self) -> None:
        _at_least("evaluate.episodes_per_task", self.episodes_per_task, 1)
        if not self.goal_noise >= 0:
            raise ArgsError(f"evaluate.goal_noise must be >= 0 (action units), got {self.goal_noise}")
        if not self.checkpoints or set(self.checkpoints) - {"offline", "online"}:
            raise ArgsError(f"evaluate.checkpoints={self.checkpoints}: expected a non-empty subset of [offline, online]")
        _at_least("evaluate.other_scenes", self.other_scenes, 0)
        _at_least("evaluate.episode_steps", self.episode_steps, 1)
        _at_least("evaluate.repeats", self.repeats, 1)
        if not self.stop_at_goal >= 0:
            raise ArgsError(f"evaluate.stop_at_goal must be >= 0 (x eps; 0: fixed-length episodes), "
                            f"got {self.stop_at_goal}")


@dataclass
class TrackingConfig:
    """Where metrics go besides each phase's metrics.jsonl."""

    backend: Literal["none", "tensorboard", "wandb"] = "none"
    """none: jsonl files only; tensorboard: <run_dir>/tensorboard; wandb: a W&B run in <run_dir>/wandb."""
    project: str = "val_lerobot"
    """W&B project name."""
    wandb_mode: Literal["offline", "online"] = "offline"
    """W&B mode: offline writes locally (sync later with `wandb sync`); online needs a W&B login."""


@dataclass
class RealConfig:
    """env=real: how episodes on a physical robot are run (the robot itself is `robot.*`)."""

    reset: Literal["prompt", "none"] = "prompt"
    """Between episodes the arm goes home, then `prompt` waits for the operator to reset the scene
    and press Enter (q stops the run after a checkpoint); `none` goes on unattended."""
    scene_seed: int = 0
    """Label of the physical scene being practised in, stored with every episode."""


@dataclass
class SimConfig:
    """env=sim: the practised and evaluated scenes' initial states p_new(s_0)."""

    start_noise: float = 0.0
    """Each online and evaluation episode starts the hand at a uniform offset within +-start_noise m
    per axis of its home pose, drawn from the episode's own seed (sim/starts.py); 0: always at home,
    so a deterministic policy repeats one trajectory per scene (at most MAX_HAND_OFFSET = 0.1)."""

    def __post_init__(self) -> None:
        from val_lerobot.sim.starts import MAX_HAND_OFFSET

        if not 0 <= self.start_noise <= MAX_HAND_OFFSET:
            raise ArgsError(f"sim.start_noise must be within 0..{MAX_HAND_OFFSET} m, got {self.start_noise}")


@dataclass
class RecipeConfig:
    """A whole `val-train` run: prior data -> representation -> affordances -> offline -> online -> eval."""

    name: str = "offline_then_online"
    """Recipe name (recipes/<name>.yaml), recorded in the run directory."""
    run_dir: Path | None = None
    """Where checkpoints, online data and the report go; default: runs/<name>-seed<seed>."""
    seed: int = 0
    """Seed of every random choice of the run (training batches, goals, rollouts)."""
    env: Literal["sim", "real"] = "sim"
    """Where the online and evaluate phases act: the built-in simulator or a real robot."""
    skip: list[str] = field(default_factory=list)
    """Phases not to run, e.g. skip=online,evaluate (see PHASES)."""
    checkpoint_every: int = 1000
    """Steps between checkpoints of a training phase (resume point after a kill)."""
    device: str = "auto"
    """Where every phase's models, latent encoding, goal sampling, replay buffer and updates run: auto (CUDA
    when torch sees a GPU, else cpu), cpu, cuda or cuda:N; simulators stay on the CPU. A rerun may change it."""
    threads: int = 0
    """Torch intra-op threads; 0 = torch's default (one per core). On a machine busy with other
    jobs, threads=1 can be several times faster: 2-thread kernels stall when one thread is
    descheduled (measured: VQ-VAE step 0.3 s with 1 thread vs 1-14 s with 2, at load 4 on 2 cores)."""
    robot: dict[str, Any] = field(default_factory=lambda: {"type": "val_sawyer"})
    """env=real: the LeRobot robot, `robot.type=<registered type>` plus its own options, e.g.
    robot.host=10.0.0.2 robot.cameras='{front: {type: opencv, index_or_path: 0}}' (val_sawyer)."""
    real: RealConfig = field(default_factory=RealConfig)
    """env=real: resets and scene label."""
    sim: SimConfig = field(default_factory=SimConfig)
    """env=sim: where each online and evaluation episode starts."""
    tracking: TrackingConfig = field(default_factory=TrackingConfig)
    """Metrics to TensorBoard / W&B (besides the jsonl files)."""
    data: DataConfig = field(default_factory=DataConfig)
    """Prior data."""
    represent: RepresentConfig = field(default_factory=lambda: RepresentConfig(steps=10_000, batch_size=128, lr=1e-3))
    """Phase 1 (VQ-VAE: paper lr 1e-3, batch 128)."""
    afford: AffordConfig = field(default_factory=AffordConfig)
    """Phase 2."""
    offline: OfflineConfig = field(default_factory=OfflineConfig)
    """Phase 3."""
    online: OnlineConfig = field(default_factory=OnlineConfig)
    """Phase 4."""
    evaluate: EvaluateConfig = field(default_factory=EvaluateConfig)
    """Phase 5."""

    def __post_init__(self) -> None:
        unknown = [p for p in self.skip if p not in PHASES]
        if unknown:
            raise ArgsError(f"skip: unknown phase(s) {', '.join(unknown)}; accepted values are {', '.join(PHASES)}")
        from val_lerobot.policies.common.device import check_device_spec

        check_device_spec("device", self.device)
        if self.threads < 0:
            raise ArgsError(f"threads must be >= 0, got {self.threads}")
        if self.checkpoint_every < 1:
            raise ArgsError(f"checkpoint_every must be >= 1, got {self.checkpoint_every}")
        self.robot.setdefault("type", "val_sawyer")
        if self.env == "sim":
            from val_lerobot.eval.goals import check_task_names

            check_task_names("evaluate.tasks", self.evaluate.tasks)
        if self.env == "real" and self.sim.start_noise > 0:
            raise ArgsError("sim.start_noise moves the simulated hand at reset; a real robot starts where its "
                            "reset puts it: drop sim.start_noise with env=real")
        if self.afford.model == "none" and "online" not in self.skip:
            raise ArgsError("afford.model=none leaves online practice without goals to practise: use "
                            "afford.model=pixelcnn (or ccvae with represent.model=ccvae), or skip=online")
        if self.offline.path is None:  # practice starts from a policy of offline.policy's settings
            self.online.policy.resolve(self.offline.policy)
        if self.env == "real" and not isinstance(self.robot.get("type"), str):
            raise ArgsError("env=real needs robot.type=<registered LeRobot robot type>, e.g. robot.type=val_sawyer")
        if self.env == "real" and self.data.root is None and self.data.repo_id is None and "collect" not in self.skip:
            raise ArgsError(
                "env=real needs prior data recorded on the robot: data.root=<dataset folder> or "
                "data.repo_id=<Hub dataset> (the recipe collects play data only in the simulator)"
            )
        if self.run_dir is None:
            self.run_dir = Path("runs") / f"{self.name}-seed{self.seed}"
