"""The scripted play policy of the prior data: interact with what is there, in a random order.

As in the paper's simulated dataset, each trajectory visits every item present in the scene in
a random order and does something with it: pulls the handle drawer out or pushes it in (by a
random amount), presses the button (which opens the second drawer), picks the object up and
puts it somewhere else (a random free spot on the table, the box, or an open drawer) or just
lifts it. With every item visited and steps to spare it keeps choosing random interactions (or
reaches to a random point, always when nothing is left to change).
Gaussian noise on every translation action, random amounts and the episode being cut at a
random length between 50 and 75 steps make trajectories end in varied states: drawers half
open, the object in mid-air, a grasp that missed.

`PlayPolicy(env, seed, noise)` follows the rollout protocol (`reset(obs, info)`, `act(obs, info)`)
and draws its `episode_length` at construction; pass that as the rollout's max_steps. One
PlayPolicy is one (repeatable) episode: reset() re-seeds it, so the same seed in the same
scene replays the same actions.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from val_lerobot.sim.experts import LIFT_TARGET_Z
from val_lerobot.sim.scene import DRAWER_FLOOR_X, DRAWER_TRAVEL, OBJECT_RANGE
from val_lerobot.sim.skills import Skill, SkillParams, SkillRunner, drawer_drop_point, drawer_info
from val_lerobot.sim.tasks import DRAWER_OPEN

PLAY_MIN_STEPS = 50
"""Shortest play trajectory (control steps); the paper's prior data: 50-75 steps."""
PLAY_MAX_STEPS = 75
"""Longest play trajectory (control steps)."""
DEFAULT_NOISE = 0.1
"""Default std of the Gaussian noise on translation actions (action units; 0.1 = 5 mm)."""

WANDER_PROB = 0.15
"""Once every item has been visited, chance that the next move is a random reach instead."""
TABLE_SPOT_RANGE = OBJECT_RANGE
"""Where the object may be put down on the table (x range, y range), the range objects start in."""
TABLE_SPOT_CLEARANCE = {"cabinet": 0.16, "button": 0.08, "box": 0.12}
"""Minimum distance of a table drop spot from each item's centre (m), so it lands on the table."""


def _cabinet_centre(p, drawer: str) -> np.ndarray:
    axis, opening, interior = drawer_info(p, drawer)
    return interior - axis * (DRAWER_FLOOR_X + opening)


class PlayPolicy:
    """Noisy scripted play in a random order over the items present.

    Args:
        env: the env (its `unwrapped.privileged()` is read every step).
        seed: decides the episode length, the order and choice of interactions, their amounts
            and the noise. Same seed, same scene: same episode.
        noise: std of Gaussian noise added to the translation actions (action units).
        min_steps, max_steps: range of the episode length (inclusive).
    """

    def __init__(
        self,
        env,
        seed: int = 0,
        noise: float = DEFAULT_NOISE,
        min_steps: int = PLAY_MIN_STEPS,
        max_steps: int = PLAY_MAX_STEPS,
    ):
        if not 1 <= min_steps <= max_steps:
            raise ValueError(f"need 1 <= min_steps <= max_steps, got {min_steps}, {max_steps}")
        self.env = env
        self.seed = int(seed)
        self.noise = float(noise)
        # Note: paper 50 steps, authors' code 75; drawn in [min_steps, max_steps] here.
        length_rng = np.random.default_rng(np.random.SeedSequence([0x91A7, self.seed, 0]))
        self.episode_length = int(length_rng.integers(min_steps, max_steps + 1))
        """Steps this episode should last (pass as the rollout's max_steps)."""
        self.runner: SkillRunner | None = None
        self._script: Skill | None = None
        self.log: list[str] = []
        """Interactions started so far this episode, in order (for analysis and tests)."""

    # --- rollout protocol -----------------------------------------------------------------
    def reset(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> None:
        rng = np.random.default_rng(np.random.SeedSequence([0x91A7, self.seed, 1]))
        self.runner = SkillRunner(self.env, rng, SkillParams(noise=self.noise))
        self.log = []
        self._script = self._play(self.runner)

    def act(self, obs: dict[str, np.ndarray], info: dict[str, Any]) -> np.ndarray:
        if self.runner is None:
            raise RuntimeError("call reset(obs, info) before act()")
        try:
            return next(self._script)
        except StopIteration:
            return self.runner.still()

    # --- the script -----------------------------------------------------------------------
    def _available(self, p, first_round: bool) -> list[str]:
        """Items one can interact with now."""
        out = []
        if p.handle_drawer_present:
            out.append("handle_drawer")
        if p.button_present and (first_round or not p.button_pressed):
            out.append("button")
        if p.object_present:
            out.append("object")
        return out

    def _play(self, r: SkillRunner) -> Skill:
        order = self._available(r.priv(), first_round=True)
        r.rng.shuffle(order)
        for item in order:
            yield from self._interact(r, item)
        while True:  # steps to spare: keep playing with whatever can still change
            choices = self._available(r.priv(), first_round=False)
            if not choices or r.rng.uniform() < WANDER_PROB:
                yield from self._wander(r)
            else:
                yield from self._interact(r, choices[int(r.rng.integers(len(choices)))])

    def _wander(self, r: SkillRunner) -> Skill:
        """Move the open hand to a random point above the table (the arm's pose varies too)."""
        self.log.append("wander")
        (x0, x1), (y0, y1) = TABLE_SPOT_RANGE
        point = np.array([r.rng.uniform(x0, x1), r.rng.uniform(y0, y1), r.rng.uniform(0.1, 0.25)])
        yield from r.move_to(point, -1.0, tol=0.02, max_steps=8)
        yield from r.hold(int(r.rng.integers(1, 4)))
        return True

    def _interact(self, r: SkillRunner, item: str) -> Skill:
        self.log.append(item)
        p = r.priv()
        if item == "handle_drawer":
            if p.handle_drawer_opening < DRAWER_OPEN:
                yield from r.open_drawer(float(r.rng.uniform(0.07, DRAWER_TRAVEL)))
            else:
                yield from r.close_drawer(float(r.rng.uniform(0.0, 0.04)))
        elif item == "button":
            # Note: the paper's play also closed the button drawer by pressing again; here the
            # press latches (scene behaviour), so the button is pressed at most once.
            yield from r.press_button()
        else:
            yield from self._move_object(r)
        # a short pause between interactions (0-2 steps)
        yield from r.hold(int(r.rng.integers(0, 3)))
        return True

    def _move_object(self, r: SkillRunner) -> Skill:
        """Pick the object up and put it somewhere: table spot, box, open drawer, or hold it up."""
        if not (yield from r.pick(lift_z=float(r.rng.uniform(0.12, LIFT_TARGET_Z)))):
            yield from r.set_grip(-1.0, steps=1)  # missed: let go and move on
            return False
        p = r.priv()
        places = ["table", "hold"]
        if p.box_present:
            places += ["box", "box"]
        for drawer in ("handle_drawer", "button_drawer"):
            if getattr(p, f"{drawer}_present") and getattr(p, f"{drawer}_opening") >= DRAWER_OPEN + 0.02:
                places += [drawer, drawer]
        place = places[int(r.rng.integers(len(places)))]
        self.log.append(f"object->{place}")
        if place == "hold":
            yield from r.hold(int(r.rng.integers(2, 6)))
            spot = self._table_spot(r)
            yield from r.place_at(lambda q: spot)
        elif place == "table":
            spot = self._table_spot(r)
            yield from r.place_at(lambda q: spot)
        elif place == "box":
            jitter = r.rng.uniform(-0.02, 0.02, size=2)
            yield from r.place_at(lambda q: r.box_point(q, jitter))
        else:
            yield from r.place_at(lambda q: drawer_drop_point(q, place), release_height=0.035)
        return True

    def _table_spot(self, r: SkillRunner) -> np.ndarray:
        """A random point on the table away from the cabinets, the button and the box."""
        p = r.priv()
        avoid = []
        for drawer in ("handle_drawer", "button_drawer"):
            if getattr(p, f"{drawer}_present"):
                avoid.append((_cabinet_centre(p, drawer), TABLE_SPOT_CLEARANCE["cabinet"]))
        if p.button_present:
            avoid.append((np.asarray(p.button_pos), TABLE_SPOT_CLEARANCE["button"]))
        if p.box_present:
            avoid.append((np.asarray(p.box_centre), TABLE_SPOT_CLEARANCE["box"]))
        (x0, x1), (y0, y1) = TABLE_SPOT_RANGE
        spot = np.zeros(3)
        for _ in range(30):
            spot = np.array([r.rng.uniform(x0, x1), r.rng.uniform(y0, y1), 0.0])
            if all(np.linalg.norm(spot[:2] - c[:2]) >= d for c, d in avoid):
                break
        return spot
