"""FIFO replay buffer of latent frames, whole episodes stored contiguously (modulo the capacity).

A frame is (z_t, a_t, terminal_t). Transition t of an episode is (z_t, a_t, z_{t+1}): its next
frame is the next slot, so no next-latent copy is stored. Per slot the buffer keeps how many
frames follow in the same episode (`steps_left`; 0 on the last frame), which makes "a future
frame of the same episode" one vectorised draw. When new frames overwrite the oldest ones, every
episode they touch is evicted whole, so a stored episode is always complete.

Goals an episode was collected with (online: an affordance sample) live in a per-episode table
of `max_episodes` rows (row = episode id mod max_episodes); a transition whose episode has no
goal there (prior data, or a row reused by a newer episode) has none to keep.

Storage lives on the buffer's `device` (the training device): a batch is gathered there, with no
host-to-device copy of its latents. Random draws come from CPU generators (the same numbers on every
device); only the drawn slot indices travel. `save` writes CPU tensors; `load` puts them on any device.
"""

from __future__ import annotations

import logging
import os
from pathlib import Path

import numpy as np
import torch
from torch import Tensor

from val_lerobot.errors import UserError

log = logging.getLogger(__name__)


def _as_tensor(name: str, x, dtype: torch.dtype, shape_tail: tuple[int, ...]) -> Tensor:
    t = torch.as_tensor(np.asarray(x) if not isinstance(x, Tensor) else x).to(dtype)
    if t.ndim != 1 + len(shape_tail) or tuple(t.shape[1:]) != shape_tail:
        raise UserError(f"replay buffer input '{name}' has shape {tuple(t.shape)}; expected (N, "
                        f"{', '.join(map(str, shape_tail))})".replace(", )", ")"))
    if t.is_floating_point() and not bool(torch.isfinite(t).all()):
        raise UserError(f"replay buffer input '{name}' holds NaN or infinite values")
    return t


class LatentReplayBuffer:
    """Preallocated ring of `capacity` latent frames with whole-episode FIFO eviction."""

    def __init__(self, capacity: int, latent_dim: int, action_dim: int, max_episodes: int | None = None,
                 device: torch.device | str = "cpu"):
        if capacity < 2:
            raise UserError(f"replay buffer capacity must be >= 2 frames, got {capacity}")
        self.capacity, self.latent_dim, self.action_dim = capacity, latent_dim, action_dim
        self.max_episodes = max_episodes or max(1, capacity // 20)
        """Rows of the per-episode goal table (episodes of the paper's 50-75 steps fit 20 per row)."""
        self.device = d = torch.device(device)
        """Where every array below lives (module doc)."""
        self.z = torch.zeros(capacity, latent_dim, device=d)
        self.action = torch.zeros(capacity, action_dim, device=d)
        self.terminal = torch.zeros(capacity, dtype=torch.bool, device=d)
        self.episode = torch.full((capacity,), -1, dtype=torch.int64, device=d)  # episode id per slot, -1: free
        self.step = torch.zeros(capacity, dtype=torch.int64, device=d)  # index of the frame in its episode
        self.steps_left = torch.full((capacity,), -1, dtype=torch.int64, device=d)  # frames after it; -1: free
        self.goals: Tensor | None = None  # (max_episodes, D), allocated with the first goal
        self.goal_owner = torch.full((self.max_episodes,), -1, dtype=torch.int64, device=d)
        self.ptr = 0  # next slot to write
        self.high_water = 0  # slots [0, high_water) have been written at least once
        self.next_episode_id = 0
        self.num_frames = 0
        self.num_transitions = 0

    # ------------------------------------------------------------------ filling
    @classmethod
    def from_arrays(cls, z, episode_index, actions, terminals=None, *, capacity: int | None = None,
                    max_episodes: int | None = None, device: torch.device | str = "cpu") -> LatentReplayBuffer:
        """A buffer seeded from a latent cache: z (N, D) per frame, episode index (N,), actions (N, A).

        Frames of one episode must be in time order; episodes may be in any order (grouped here,
        stably). If the frames exceed `capacity`, the oldest (lowest-index) episodes are dropped.
        """
        ep = np.asarray(episode_index).reshape(-1).astype(np.int64)
        for name, x in (("z", z), ("actions", actions)):
            if len(np.shape(x)) != 2:
                raise UserError(f"replay buffer input '{name}' has shape {tuple(np.shape(x))}; expected (N, width)")
        z_t = _as_tensor("z", z, torch.float32, tuple(np.shape(z)[1:]))
        a_t = _as_tensor("actions", actions, torch.float32, tuple(np.shape(actions)[1:]))
        n = len(ep)
        if z_t.shape[0] != n or a_t.shape[0] != n:
            raise UserError(f"replay buffer inputs disagree: {z_t.shape[0]} latents, {a_t.shape[0]} "
                            f"actions, {n} episode indices")
        term = (torch.zeros(n, dtype=torch.bool) if terminals is None
                else torch.as_tensor(np.asarray(terminals).reshape(-1)).bool())
        order = np.argsort(ep, kind="stable")
        ep = ep[order]
        ids, starts, lengths = np.unique(ep, return_index=True, return_counts=True)
        capacity = capacity or n
        keep = np.cumsum(lengths[::-1])[::-1] <= capacity  # newest episodes that fit
        if not keep.all():
            log.warning("replay buffer: %d frames exceed capacity %d; dropping the %d oldest episodes",
                        n, capacity, int((~keep).sum()))
        if (lengths[keep] < 2).any():
            bad = ids[keep][lengths[keep] < 2][:5].tolist()
            raise UserError(f"replay buffer: episode(s) {bad} have a single frame; an episode needs >= 2 "
                            f"frames to hold a transition")
        first = int(starts[keep][0]) if keep.any() else n
        buf = cls(capacity, z_t.shape[1], a_t.shape[1], max_episodes, device)
        if first == 0 and bool((order[1:] > order[:-1]).all()):  # already grouped: no reordered copy
            buf._write_many(z_t, a_t, term, lengths[keep])
        else:
            sel = torch.as_tensor(order[first:], device=z_t.device)
            buf._write_many(z_t[sel], a_t[sel], term[sel], lengths[keep])
        return buf

    def add_episode(self, z, actions, terminals=None, goal=None) -> int:
        """Append one episode of T >= 2 frames (z (T, D), actions (T, A); the last action is unused).

        `terminals[t]` (T,) marks that the env terminated on the transition from frame t to t+1
        (time limits are not terminations).

        `goal` (D,) is the goal the episode was collected with (kept by the "keep" relabelling).
        Returns the episode id.
        """
        z_t = _as_tensor("z", z, torch.float32, (self.latent_dim,))
        a_t = _as_tensor("actions", actions, torch.float32, (self.action_dim,))
        T = z_t.shape[0]
        if a_t.shape[0] != T:
            raise UserError(f"episode has {T} latents but {a_t.shape[0]} actions; expected one action per frame")
        if not 2 <= T <= self.capacity:
            raise UserError(f"episode has {T} frames; expected 2 <= T <= capacity ({self.capacity})")
        term = torch.zeros(T, dtype=torch.bool) if terminals is None else torch.as_tensor(terminals).bool().reshape(T)
        episode_id = self.next_episode_id
        self._write_many(z_t, a_t, term, np.array([T]))
        if goal is not None:
            g = _as_tensor("goal", torch.as_tensor(goal).reshape(1, -1), torch.float32, (self.latent_dim,))
            if self.goals is None:
                self.goals = torch.zeros(self.max_episodes, self.latent_dim, device=self.device)
            row = episode_id % self.max_episodes
            self.goals[row] = g[0].to(self.device)
            self.goal_owner[row] = episode_id
        return episode_id

    def _write_many(self, z: Tensor, a: Tensor, term: Tensor, lengths: np.ndarray) -> None:
        """Write consecutive episodes (frames concatenated, `lengths` frames each) at the pointer."""
        n = int(lengths.sum())
        if n == 0:
            return
        slots = (self.ptr + torch.arange(n, device=self.device)) % self.capacity
        self._evict_overlapping(slots)
        ids = self.next_episode_id + np.repeat(np.arange(len(lengths)), lengths)
        ends = np.cumsum(lengths)
        step = np.arange(n) - np.repeat(ends - lengths, lengths)
        steps_left = np.repeat(lengths, lengths) - 1 - step
        self.z[slots] = z.to(self.device)
        self.action[slots] = a.to(self.device)
        self.terminal[slots] = term.to(self.device)
        self.episode[slots] = torch.as_tensor(ids, device=self.device)
        self.step[slots] = torch.as_tensor(step, device=self.device)
        self.steps_left[slots] = torch.as_tensor(steps_left, device=self.device)
        self.next_episode_id += len(lengths)
        self.high_water = max(self.high_water, min(self.capacity, self.ptr + n))
        self.ptr = (self.ptr + n) % self.capacity
        self.num_frames += n
        self.num_transitions += n - len(lengths)

    def _evict_overlapping(self, slots: Tensor) -> None:
        """Free every stored episode that has a frame in `slots` (all of its frames)."""
        occupied = self.episode[slots]
        victims = torch.unique(occupied[occupied >= 0])
        for victim in victims.tolist():  # one or two episodes per write: not a hot path
            s = int(slots[(occupied == victim).nonzero()[0, 0]])
            start = s - int(self.step[s])
            length = int(self.step[s] + self.steps_left[s]) + 1
            span = (start + torch.arange(length, device=self.device)) % self.capacity
            self.episode[span] = -1
            self.steps_left[span] = -1
            self.num_frames -= length
            self.num_transitions -= length - 1

    # ------------------------------------------------------------------ sampling (vectorised)
    def _rejection_sample(self, n: int, accept, rate: float, generator: torch.Generator | None) -> Tensor:
        """n slots drawn uniformly from [0, high_water) among those where accept(slots) holds."""
        out, have = [torch.empty(0, dtype=torch.int64, device=self.device)], 0
        while have < n:
            m = int((n - have) / max(rate, 1e-3) * 1.1) + 16
            cand = torch.randint(0, self.high_water, (m,), generator=generator).to(self.device)
            cand = cand[accept(cand)]
            out.append(cand)
            have += cand.numel()
        return torch.cat(out)[:n]

    def sample_transitions(self, n: int, generator: torch.Generator | None = None, from_episode: int = 0) -> Tensor:
        """Slots of n transitions drawn uniformly (with replacement) from all stored transitions, or with
        `from_episode` > 0 from those of the episodes added since the one with that id (`next_episode_id`
        before them): online practice's, in a buffer seeded with the prior data."""
        if from_episode > 0:
            stored = self.transitions_since(from_episode)
            if stored == 0:
                raise UserError(f"the replay buffer holds no transitions of episode {from_episode} or later")
            return self._rejection_sample(n, lambda s: (self.steps_left[s] >= 1) & (self.episode[s] >= from_episode),
                                          stored / self.high_water, generator)
        if self.num_transitions == 0:
            raise UserError("the replay buffer holds no transitions (add episodes of >= 2 frames first)")
        return self._rejection_sample(n, lambda s: self.steps_left[s] >= 1,
                                      self.num_transitions / self.high_water, generator)

    def transitions_since(self, from_episode: int) -> int:
        """How many stored transitions belong to episodes with id >= from_episode."""
        hw = self.high_water
        return int(((self.steps_left[:hw] >= 1) & (self.episode[:hw] >= from_episode)).sum())

    def sample_frames(self, n: int, generator: torch.Generator | None = None) -> Tensor:
        """Slots of n stored frames drawn uniformly: states some rollout reached."""
        if self.num_frames == 0:
            raise UserError("the replay buffer is empty")
        return self._rejection_sample(n, lambda s: self.steps_left[s] >= 0,
                                      self.num_frames / self.high_water, generator)

    def future_slots(self, idx: Tensor, generator: torch.Generator | None = None) -> Tensor:
        """For transition slots idx: a frame t' drawn uniformly from t+1 .. last of the same episode."""
        u = torch.rand(idx.shape, generator=generator).to(idx.device)
        k = 1 + (u * self.steps_left[idx]).long().clamp(max=self.steps_left[idx] - 1)
        return (idx + k) % self.capacity

    def next_slots(self, idx: Tensor) -> Tensor:
        """Slots of the next frames z_{t+1}."""
        return (idx + 1) % self.capacity

    def first_slots(self, idx: Tensor) -> Tensor:
        """Slots of the first frames z_0 of the episodes of idx."""
        return (idx - self.step[idx]) % self.capacity

    def kept_goals(self, idx: Tensor) -> tuple[Tensor, Tensor]:
        """(has_goal (n,) bool, table rows (n,)) for the goals the episodes of idx were collected with."""
        ep = self.episode[idx]
        rows = ep % self.max_episodes
        return self.goal_owner[rows] == ep, rows

    def __len__(self) -> int:
        return self.num_frames

    # ------------------------------------------------------------------ checkpoints
    _ARRAYS = ("z", "action", "terminal", "episode", "step", "steps_left")
    _COUNTERS = ("capacity", "latent_dim", "action_dim", "max_episodes", "ptr", "high_water",
                 "next_episode_id", "num_frames", "num_transitions")

    def save(self, path: str | Path) -> None:
        """Write the filled part of the buffer to one safetensors file (temp name, then rename)."""
        from safetensors.torch import save_file

        path = Path(path)
        n = self.high_water
        tensors = {name: getattr(self, name)[:n].cpu().contiguous() for name in self._ARRAYS}
        tensors["goal_owner"] = self.goal_owner.cpu()
        if self.goals is not None:
            tensors["goals"] = self.goals.cpu()
        meta = {"val_lerobot": "LatentReplayBuffer", **{k: str(getattr(self, k)) for k in self._COUNTERS}}
        tmp = path.with_name(f".{path.name}.tmp")
        save_file(tensors, str(tmp), metadata=meta)
        os.replace(tmp, path)

    @classmethod
    def load(cls, path: str | Path, device: torch.device | str = "cpu") -> LatentReplayBuffer:
        """Read a buffer written by `save` (same capacity, contents, pointer and episode ids) onto `device`."""
        from safetensors import safe_open

        path = Path(path)
        try:
            with safe_open(str(path), framework="pt") as f:
                meta = f.metadata() or {}
                if meta.get("val_lerobot") != "LatentReplayBuffer":
                    raise UserError(f"{path} is not a replay buffer written by LatentReplayBuffer.save")
                tensors = {k: f.get_tensor(k) for k in f.keys()}
        except UserError:
            raise
        except Exception as e:  # missing, truncated or not safetensors (SafetensorError is no OSError)
            raise UserError(f"cannot read replay buffer {path}: {e}") from e
        c = {k: int(meta[k]) for k in cls._COUNTERS}
        buf = cls(c["capacity"], c["latent_dim"], c["action_dim"], c["max_episodes"], device)
        n = c["high_water"]
        for name in cls._ARRAYS:
            getattr(buf, name)[:n] = tensors[name]
        buf.goal_owner = tensors["goal_owner"].to(buf.device)
        buf.goals = None if tensors.get("goals") is None else tensors["goals"].to(buf.device)
        for k in ("ptr", "high_water", "next_episode_id", "num_frames", "num_transitions"):
            setattr(buf, k, c[k])
        return buf
