"""The AWAC settings a recipe chooses: `offline.policy.*` (the policy it trains) and `online.policy.*`
(what practice changes). Each field is the `AWACConfig` field of the same name, with its default; the checks
are AWACConfig's own."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from val_lerobot.errors import ArgsError
from val_lerobot.policies.awac.configuration_awac import AWACConfig


@dataclass(frozen=True)
class AWACKnobs:
    """The settings of the AWAC policy a recipe trains (the rest of AWACConfig at its defaults)."""

    beta: float = AWACConfig.beta
    """Temperature of the advantage weights softmax(A / beta) (paper: 0.3); much larger (1e6) is goal-conditioned
    behaviour cloning (docs/findings.md, "The learner's settings")."""
    critic: bool = AWACConfig.critic
    """Train the twin critics (the paper). false: behaviour cloning without them, every advantage weight 1 as with
    beta -> inf, about 3.6x fewer FLOPs per update (docs/rl.md, "Behaviour cloning without critics")."""
    bf16: bool = AWACConfig.bf16
    """Run the networks under bfloat16 autocast where bf16 is native (fp32 on a CPU without it)."""

    def __post_init__(self) -> None:
        config(self)  # AWACConfig's checks: one line naming the field (the parser adds where it was given)

    def fields(self) -> dict:
        """These settings as AWACConfig keyword arguments."""
        return dataclasses.asdict(self)


@dataclass(frozen=True)
class PracticeKnobs:
    """What online practice changes in the policy it starts from; an unset field keeps that policy's setting
    (the offline phase's, or the one saved with offline.path)."""

    beta: float | None = None
    """AWAC temperature during practice; default: the offline policy's. E.g. offline.policy.beta=1e6 (cloning)
    then online.policy.beta=3 (AWAC-weighted practice, the headline recipe's). Needs critics."""
    critic: bool | None = None
    """Train the critics during practice; default: as the offline policy did. false practises by behaviour cloning
    without them; true trains them in practice even for a policy cloned without them."""
    exploration_scale: float = AWACConfig.exploration_scale
    """Practice actions are mu + this x sigma x noise, sigma the policy's learned standard deviation: 1 samples the
    policy (the paper's), smaller practises closer to the mean action that evaluation uses."""

    def __post_init__(self) -> None:
        self.resolve(AWACKnobs())  # the values' own checks, and beta without critics

    def resolve(self, start) -> dict:
        """The AWACConfig changes that practice makes to a policy configured as `start` (an AWACConfig or
        AWACKnobs): exploration_scale always, beta and critic where given. ArgsError where practice would weight
        by advantages (beta given) without critics to compute them."""
        changes = {"exploration_scale": self.exploration_scale}
        changes.update({k: v for k, v in (("beta", self.beta), ("critic", self.critic)) if v is not None})
        if self.beta is not None and not changes.get("critic", start.critic):
            whose = ("online.policy.critic=false trains none" if self.critic is False else
                     "offline.policy.critic=false trains none" if isinstance(start, AWACKnobs) else
                     "the offline policy was trained without them")
            raise ArgsError(f"online.policy.beta={self.beta:g} weights practice by the critics' advantages, but {whose}: "
                            "leave online.policy.beta unset (practice by behaviour cloning) or give "
                            "online.policy.critic=true")
        config(AWACKnobs(), **changes)
        return changes


def config(knobs: AWACKnobs, **fields) -> AWACConfig:
    """An AWACConfig of these settings and further fields; its check of a value raises ValueError."""
    return AWACConfig(device="cpu", **{**knobs.fields(), **fields})
