"""Observation history: a policy's input extended with past samples of chosen observation entries.

An MLP policy has no memory. The ``preview`` observation gives the gust 10, 20 and 40 m ahead
now, but the air between the wing and the nearest preview point was seen in the last second
and is gone from the observation. :class:`ObservationHistory` appends the past ``length``
samples, every ``stride`` agent steps, of the chosen entries: with ``preview_w_10m``, length 20,
stride 1 and the 0.05 s agent step at 10 m/s, the policy sees the vertical gust at 10, 9.5, ...,
0.5 m ahead. :class:`HistoryBuffer` is the same bookkeeping for a controller that is called
step by step (:class:`~gustenv.benchmark.PolicyController`), so a trained policy sees in
evaluation exactly the input it was trained on.

Augmented observation: ``[obs, obs[idx] at lag stride, obs[idx] at lag 2 stride, ...,
obs[idx] at lag length * stride]``, the samples before the episode's first step padded with
the reset observation.
"""

from __future__ import annotations

from collections import deque

import gymnasium as gym
import numpy as np

__all__ = ["HistoryBuffer", "ObservationHistory", "history_index"]


def history_index(env, entries) -> np.ndarray:
    """Indices into ``env``'s observation of ``entries``: observation names
    (``env.observation_index``) or group names (every entry of the group), in order given.
    ValueError names an unknown one and lists the valid names."""
    env = env.unwrapped
    groups = {}
    for i, e in enumerate(env.observation_entries):
        groups.setdefault(e.group, []).append(i)
    idx = []
    for name in entries:
        if name in env.observation_index:
            idx.append(env.observation_index[name])
        elif name in groups:
            idx.extend(groups[name])
        else:
            raise ValueError(f"history entry {name!r} is neither an observation entry nor a "
                             f"group of this env; valid groups {sorted(groups)}, entries "
                             f"{list(env.observation_index)}")
    if not idx:
        raise ValueError("history needs at least one entry")
    return np.asarray(idx, dtype=int)


class HistoryBuffer:
    """Past samples of ``obs[index]`` at lags ``stride, 2 stride, ..., length * stride``.

    Parameters
    ----------
    index : array of int
        Observation entries to remember.
    length : int
        Number of past samples (>= 1).
    stride : int
        Agent steps between them (>= 1).
    """

    def __init__(self, index, length: int, stride: int = 1):
        if int(length) < 1 or int(stride) < 1:
            raise ValueError(f"history length and stride must be >= 1; got length {length}, "
                             f"stride {stride}")
        self.index = np.asarray(index, dtype=int)
        self.length, self.stride = int(length), int(stride)
        self._past = deque(maxlen=self.length * self.stride)

    @property
    def size(self) -> int:
        """Entries the history adds to the observation."""
        return self.length * self.index.size

    def _augment(self, obs) -> np.ndarray:
        past = list(self._past)          # oldest first; lag k sits at past[-k]
        lagged = [past[-k * self.stride] for k in range(1, self.length + 1)]
        out = np.concatenate([np.asarray(obs, dtype=np.float32).ravel(), *lagged])
        self._past.append(np.asarray(obs, dtype=np.float32)[self.index])
        return out

    def reset(self, obs) -> np.ndarray:
        """Start an episode: pad the history with ``obs``; the augmented observation."""
        self._past.clear()
        self._past.extend([np.asarray(obs, dtype=np.float32)[self.index]] * self._past.maxlen)
        return self._augment(obs)

    def push(self, obs) -> np.ndarray:
        """The augmented observation of the next step's ``obs``."""
        if len(self._past) < self._past.maxlen:
            raise RuntimeError("HistoryBuffer.push before reset")
        return self._augment(obs)


class ObservationHistory(gym.Wrapper):
    """Append the history of ``entries`` (names or groups, :func:`history_index`) to the
    observation; bounds of the appended entries are those of the originals."""

    def __init__(self, env, entries, length: int, stride: int = 1):
        super().__init__(env)
        self.entries = tuple(entries)
        self.buffer = HistoryBuffer(history_index(env, self.entries), length, stride)
        low, high = env.observation_space.low, env.observation_space.high
        idx = self.buffer.index
        self.observation_space = gym.spaces.Box(
            np.concatenate([low, np.tile(low[idx], self.buffer.length)]),
            np.concatenate([high, np.tile(high[idx], self.buffer.length)]), dtype=np.float32)

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self.buffer.reset(obs), info

    def step(self, action):
        obs, r, term, trunc, info = self.env.step(action)
        return self.buffer.push(obs), r, term, trunc, info
