"""Stable-Baselines3 on our products: a Rust-stepped SB3 ``VecEnv`` and the greedy policy of
a trained model as an exact :class:`~ldgba_rl.Policy` (docs/gym.md).

Importing this module needs ``stable-baselines3`` (the ``sb3`` extra).
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
from gymnasium import spaces
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices

from ldgba_rl._ldgba import EnvBatch, Policy, RelaxedProduct, evaluate
from ldgba_rl.envs import InvalidAction, _resolve, discount_ceiling

__all__ = ["Encoder", "ExactCheckpoints", "Features", "Moves", "ProductVecEnv", "greedy_policy",
           "move_table"]

Features = Literal["factored", "onehot"]
"""``"onehot"``: one-hot of the product state; ``"factored"``: one-hot of s, of the label
index l, of q (and of the hard monitor state h), then the frontier's bits T."""

Moves = Literal["all", "free"]
"""``"all"``: action ``a`` is row index ``a`` (wrapped onto the row, as ``ProductEnv``);
``"free"``: action ``a`` is the ``a``-th move of cost 0 of the state (wrapped), every move
where none costs 0."""

_SEED_MOD = 2**64


def move_table(product: RelaxedProduct, max_actions: int, moves: Moves) -> np.ndarray:
    """``table[x, a]``: the row index that action `a` takes in product state `x`.

    With ``"free"`` the actions are the moves of cost 0 (those the standard product allows:
    the MDP action paired with the edge the label seen allows, and ε-jumps), so no action
    violates the task where a free move exists. This loses no satisfaction probability: the
    runs that satisfy φ take no move of positive cost, so replacing each costly choice of a
    policy by a free one keeps every one of its satisfying runs."""
    n = product.num_states
    rows = [product.row(x)[1] for x in range(n)]
    if moves == "all":
        return np.arange(max_actions)[None, :] % np.maximum(np.array(rows), 1)[:, None]
    if moves != "free":
        raise ValueError(f"moves must be 'all' or 'free', not {moves!r}")
    free = [[u for u in range(k) if product.action_info(x, u)[3] == 0] for x, k in enumerate(rows)]
    width = max(1, max(len(f) for f in free))
    table = np.zeros((n, width), dtype=np.int64)
    for x, f in enumerate(free):
        choices = np.array(f if f else range(max(1, rows[x])), dtype=np.int64)
        table[x] = choices[np.arange(width) % len(choices)]
    return table


class Encoder:
    """Observation vectors (float32) of product states, built on demand: a product of 100 000
    states would need gigabytes as a dense table."""

    def __init__(self, product: RelaxedProduct, max_labels: int, kind: Features) -> None:
        n = product.num_states
        if kind == "onehot":
            self.hot = np.arange(n, dtype=np.int64)[:, None]
            self.bits = np.zeros((n, 0), dtype=np.float32)
            self.dim = n
            return
        if kind != "factored":
            raise ValueError(f"features must be 'factored' or 'onehot', not {kind!r}")
        parts = np.array([product.decode(x) for x in range(n)], dtype=np.int64).reshape(n, 4)
        sizes = [product.num_mdp_states, max_labels, product.num_automaton_states]
        columns = [parts[:, 0], parts[:, 1], parts[:, 2]]
        if product.hard is not None:
            sizes.append(product.num_hard_states)
            columns.append(np.array([product.hard_state(x) for x in range(n)], dtype=np.int64))
        offsets = np.cumsum([0, *sizes[:-1]])
        # The column of each one-hot block's 1, per state.
        self.hot = np.stack([col + off for col, off in zip(columns, offsets)], axis=1)
        bits = 1 << np.arange(product.num_acceptance_sets, dtype=np.int64)
        self.bits = ((parts[:, 3:4] & bits) != 0).astype(np.float32)
        self.dim = int(sum(sizes)) + product.num_acceptance_sets

    def __call__(self, states: np.ndarray) -> np.ndarray:
        """The observations of `states` (one row each)."""
        xs = np.asarray(states, dtype=np.int64).reshape(-1)
        out = np.zeros((len(xs), self.dim), dtype=np.float32)
        out[np.arange(len(xs))[:, None], self.hot[xs]] = 1.0
        if self.bits.shape[1]:
            out[:, self.dim - self.bits.shape[1]:] = self.bits[xs]
        return out


class ProductVecEnv(VecEnv):
    """`num_envs` episodes of a product as an SB3 ``VecEnv``, all stepped in one Rust call
    (``EnvBatch``), with :class:`~ldgba_rl.envs.DiscountAsTermination` built in.

    Observations are float32 vectors (:class:`Encoder`, `features`); action ``a`` takes
    row index ``moves[x, a]`` (:func:`move_table`: every row index, or the moves of cost 0
    with ``moves="free"``). After a move of discount γ_k
    (``info["discount"]`` of ``ProductEnv``) an episode ends with probability
    1 − γ_k / `gamma` (`gamma` defaulting to the product's largest discount), so a learner
    given ``gamma=env.gamma`` optimises our objective; ``gamma=1`` with
    ``discount_termination=False`` leaves the episodes alone. Ended episodes restart at once,
    SB3-style, with ``terminal_observation`` and ``TimeLimit.truncated`` in their info.
    ``env_method("action_masks")`` gives the masks (sb3-contrib's ``MaskablePPO``).
    """

    def __init__(
        self,
        product: RelaxedProduct | None = None,
        num_envs: int = 16,
        *,
        scenario: str | Path | None = None,
        random_start: bool | None = None,
        horizon: int | None = None,
        features: Features = "factored",
        moves: Moves = "all",
        gamma: float | None = None,
        discount_termination: bool = True,
        invalid_action: InvalidAction = "wrap",
        seed: int | None = None,
    ) -> None:
        product, horizon, random_start = _resolve(product, scenario, horizon, random_start)
        self.product = product
        self.horizon = horizon
        self.random_start = random_start
        self.render_mode = None
        self.discount_termination = discount_termination
        self.gamma = discount_ceiling(product) if gamma is None else float(gamma)
        if not 0 < self.gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], not {self.gamma}")
        self._batch = EnvBatch(product, num_envs, random_start=random_start, horizon=horizon,
                               invalid_action=invalid_action)
        self.observe = Encoder(product, self._batch.max_labels, features)
        """The observations of given product states (``env.observe(states)``)."""
        self.moves = move_table(product, self._batch.max_actions, moves)
        """``moves[x, a]``: the row index action `a` takes in state `x`."""
        space = spaces.Box(0.0, 1.0, shape=(self.observe.dim,), dtype=np.float32)
        super().__init__(num_envs, space, spaces.Discrete(self.moves.shape[1]))
        self._kill = np.random.default_rng(None if seed is None else [seed % _SEED_MOD, 1])
        self._base_seed = seed
        self._actions = np.zeros(num_envs, dtype=np.int64)
        self._masks: np.ndarray | None = None

    def reset(self) -> np.ndarray:
        """Restart every episode (with the seeds of ``seed()``, else the constructor's seed
        on the first reset: episode i gets seed + i)."""
        for i in range(self.num_envs):
            s = self._seeds[i]
            if s is None and self._base_seed is not None:
                s = self._base_seed + i
            self._batch.reset(i, None if s is None else s % _SEED_MOD)
        self._base_seed = None
        self._reset_seeds()
        return self.observe(self._batch.states())

    def step_async(self, actions: np.ndarray) -> None:
        """Remember the actions; ``step_wait`` steps."""
        a = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)
        if np.any((a < 0) | (a >= self.moves.shape[1])):
            raise ValueError(f"actions must be in [0, {self.moves.shape[1]}), got {a}")
        self._actions = self.moves[self._batch.states(), a]

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict[str, Any]]]:
        """One Rust step of every episode, then the discount terminations and restarts."""
        nxt, rew, cost, disc, earned, _rnd, term, trunc, _taken, _mask = self._batch.step(
            self._actions, autoreset=False
        )
        if np.any(disc > self.gamma * (1 + 1e-12)):
            raise ValueError(f"a move has discount {disc.max()} > gamma {self.gamma}")
        killed = np.zeros(self.num_envs, dtype=bool)
        if self.discount_termination:
            killed = ~term & (self._kill.random(self.num_envs) >= disc / self.gamma)
        done = term | trunc | killed
        obs = self.observe(nxt)
        infos: list[dict[str, Any]] = [
            {"cost": float(c), "earned": bool(e)} for c, e in zip(cost, earned)
        ]
        for i in np.flatnonzero(done):
            infos[i]["terminal_observation"] = obs[i].copy()
            infos[i]["TimeLimit.truncated"] = bool(trunc[i] and not term[i] and not killed[i])
            infos[i]["discount_terminated"] = bool(killed[i])
            obs[i] = self.observe(np.array([self._batch.reset(int(i))]))[0]
        return obs, rew.astype(np.float32), done, infos

    def action_masks(self) -> np.ndarray:
        """The masks of the current states (num_envs × actions, bool): the actions that are
        distinct moves (the first k of a state with k moves to choose from)."""
        return self.masks[self._batch.states()]

    @property
    def masks(self) -> np.ndarray:
        """The mask of every product state (num_states × actions, bool)."""
        if self._masks is None:
            m = self.moves
            # Action a is a distinct move until the choices wrap round to the first one.
            first_repeat = np.array([_period(row) for row in m])
            self._masks = np.arange(m.shape[1])[None, :] < first_repeat[:, None]
        return self._masks

    def close(self) -> None:
        """Nothing to release."""

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        """The attribute of this object, once per selected episode."""
        return [getattr(self, attr_name)] * len(list(self._get_indices(indices)))

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        """Set an attribute (shared by all episodes)."""
        setattr(self, attr_name, value)

    def env_method(self, method_name: str, *method_args: Any, indices: VecEnvIndices = None,
                   **method_kwargs: Any) -> list[Any]:
        """``action_masks`` per episode (the call MaskablePPO makes); other methods are
        called once on this object and the result repeated."""
        idx = list(self._get_indices(indices))
        if method_name == "action_masks":
            return list(self.action_masks()[idx])
        result = getattr(self, method_name)(*method_args, **method_kwargs)
        return [result] * len(idx)

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        """No episode is a Gymnasium wrapper."""
        return [False] * len(list(self._get_indices(indices)))


def _period(row: np.ndarray) -> int:
    """How many leading entries of a wrapped move row are distinct."""
    repeats = np.flatnonzero(row[1:] == row[0])
    return int(repeats[0]) + 1 if len(repeats) else len(row)


def greedy_policy(model: Any, env: ProductVecEnv, chunk: int = 4096) -> Policy:
    """The model's deterministic action in every product state (`chunk` states per
    ``predict``), taken through `env`'s move table, as an exact :class:`Policy` of `env`'s
    product (for ``ldgba_rl.evaluate``); masked models (sb3-contrib) get each state's mask."""
    n = env.product.num_states
    masked = "action_masks" in model.predict.__code__.co_varnames
    actions = np.empty(n, dtype=np.int64)
    for lo in range(0, n, chunk):
        xs = np.arange(lo, min(n, lo + chunk))
        kwargs = {"action_masks": env.masks[xs]} if masked else {}
        a, _ = model.predict(env.observe(xs), deterministic=True, **kwargs)
        actions[xs] = np.asarray(a, dtype=np.int64).reshape(-1)
    rows = env.moves[np.arange(n), actions]
    return Policy.from_json(json.dumps({
        "format": "ldgba-rl-policy", "version": 2,
        "product": json.loads(env.product.to_json()), "actions": [int(u) for u in rows],
    }))


class ExactCheckpoints(BaseCallback):
    """Every `every` steps, evaluates the model's greedy policy exactly
    (:func:`greedy_policy`, ``ldgba_rl.evaluate``) and records ``(steps, seconds, p_exact,
    value)`` in ``history``; stops training once p_exact reaches `target` (None: never)."""

    def __init__(self, env: ProductVecEnv, every: int, target: float | None = None,
                 say: Any = None) -> None:
        super().__init__()
        self.env, self.every, self.target, self.say = env, every, target, say
        self.history: list[tuple[int, float, float, float]] = []
        """``(steps, seconds since training started, p_exact, value)`` per checkpoint."""
        self._next = every
        self._start = time.perf_counter()

    def _on_training_start(self) -> None:
        self._start = time.perf_counter()

    def _on_step(self) -> bool:
        if self.num_timesteps < self._next:
            return True
        self._next += self.every
        ev = evaluate(self.env.product, greedy_policy(self.model, self.env))
        row = (self.num_timesteps, time.perf_counter() - self._start, ev.p_exact, ev.value)
        self.history.append(row)
        if self.say is not None:
            self.say(f"{row[0]} steps, {row[1]:.0f} s: greedy policy p_exact {ev.p_exact:.6f}, "
                     f"value {ev.value:.6f}")
        return self.target is None or ev.p_exact < self.target
