"""Gymnasium environments over a :class:`~ldgba_rl.RelaxedProduct`, stepped in Rust.

Importing this module needs ``gymnasium`` (the ``gym`` extra) and registers the id
``ldgba_rl/Product-v0`` (single and vector entry points); ``import ldgba_rl`` alone never
imports gymnasium. See ``docs/gym.md``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from ldgba_rl._ldgba import MDP, Automaton, EnvBatch, RelaxedProduct

__all__ = ["ENV_ID", "DiscountAsTermination", "discount_ceiling", "ProductEnv", "VectorProductEnv"]

ENV_ID = "ldgba_rl/Product-v0"
"""The registered id: ``gymnasium.make(ENV_ID, product=...)`` or ``scenario=...``, and
``gymnasium.make_vec(ENV_ID, n, vectorization_mode="vector_entry_point", ...)``."""

Observation = Literal["discrete", "dict"]
InvalidAction = Literal["wrap", "raise"]

_SEED_MOD = 2**64


def _observation_space(p: RelaxedProduct, max_labels: int, kind: str) -> spaces.Space[Any]:
    if kind == "discrete":
        return spaces.Discrete(p.num_states)
    if kind == "dict":
        parts: dict[str, spaces.Space[Any]] = {
            "s": spaces.Discrete(p.num_mdp_states),
            "l": spaces.Discrete(max_labels),
            "q": spaces.Discrete(p.num_automaton_states),
            "T": spaces.MultiBinary(p.num_acceptance_sets),
        }
        if p.hard is not None:
            parts["h"] = spaces.Discrete(p.num_hard_states)
        return spaces.Dict(parts)
    raise ValueError(f"observation must be 'discrete' or 'dict', not {kind!r}")


def _resolve(
    product: RelaxedProduct | None,
    scenario: str | Path | None,
    horizon: int | None,
    random_start: bool | None,
) -> tuple[RelaxedProduct, int | None, bool]:
    """The product, horizon and random start: given ones win over the scenario's ``[train]``."""
    if (product is None) == (scenario is None):
        raise ValueError("give exactly one of product= and scenario=")
    if scenario is None:
        assert product is not None
        return product, horizon, bool(random_start)
    from ldgba_rl import scenarios
    from ldgba_rl.scenario import Scenario

    sc = Scenario.from_toml(scenarios.resolve(scenario))
    t = sc.train_params
    if horizon is None:
        horizon = t.get("horizon")
    if random_start is None:
        random_start = bool(t.get("random_start", False))
    return sc.product(), horizon, random_start


def _frontier_bits(frontier: int, n_sets: int) -> np.ndarray:
    return np.array([(frontier >> k) & 1 for k in range(n_sets)], dtype=np.int8)


class ProductEnv(gym.Env[Any, np.int64]):
    """One episode of the product MDP: observation the product state (a ``Discrete`` index or
    a dict of (s, l, q, T)), action an index into the state's Q-row, reward the product's.

    ``info`` carries ``action_mask`` (int8, 1 for the allowed moves of the new state),
    ``cost``, ``discount``, ``earned``, ``round`` and ``product_action`` (the row index taken).
    An action outside the mask takes allowed move ``action mod k`` with
    ``invalid_action="wrap"`` (the default: agents without masks still act in the product) or
    raises ``ValueError`` with ``"raise"``. Episodes truncate after ``horizon`` steps; in the
    standard product, entering the rejecting sink (no allowed move) terminates.
    """

    metadata: dict[str, Any] = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        product: RelaxedProduct | None = None,
        *,
        scenario: str | Path | None = None,
        random_start: bool | None = None,
        horizon: int | None = None,
        observation: Observation = "discrete",
        invalid_action: InvalidAction = "wrap",
        render_mode: str | None = None,
    ) -> None:
        if render_mode not in (None, *self.metadata["render_modes"]):
            raise ValueError(
                f"render_mode must be None, 'ansi' or 'rgb_array', not {render_mode!r}"
            )
        product, horizon, random_start = _resolve(product, scenario, horizon, random_start)
        self.product = product
        self.random_start = random_start
        self.horizon = horizon
        self.observation = observation
        self.invalid_action = invalid_action
        self.render_mode = render_mode
        self._batch = EnvBatch(
            product, 1, random_start=random_start, horizon=horizon, invalid_action=invalid_action
        )
        self.observation_space = _observation_space(
            product, self._batch.max_labels, observation
        )
        self.action_space = spaces.Discrete(self._batch.max_actions)
        self._state = int(self._batch.states()[0])
        self._seeded = False
        self._renderer: Any = None
        self._trace = _Trace()

    def _obs(self, x: int) -> Any:
        if self.observation == "discrete":
            return np.int64(x)
        s, l, q, t = self.product.decode(x)
        obs = {
            "s": np.int64(s),
            "l": np.int64(l),
            "q": np.int64(q),
            "T": _frontier_bits(t, self.product.num_acceptance_sets),
        }
        if self.product.hard is not None:
            obs["h"] = np.int64(self.product.hard_state(x))
        return obs

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode; a given `seed` fixes it and every later one until the next seed."""
        super().reset(seed=seed)
        if seed is not None:
            rust_seed: int | None = seed % _SEED_MOD
        elif not self._seeded:
            # Unseeded first reset: draw from Gymnasium's (entropy-seeded) generator.
            rust_seed = int(self.np_random.integers(0, 2**63))
        else:
            rust_seed = None
        self._seeded = True
        self._state = self._batch.reset(0, rust_seed)
        self._trace = _Trace()
        return self._obs(self._state), {"action_mask": self._batch.masks()[0]}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Move once; see the class docstring for the meaning of `action` and ``info``."""
        a = np.asarray([action], dtype=np.int64)
        nxt, rew, cost, disc, earned, rnd, term, trunc, taken, mask = self._batch.step(
            a, autoreset=False
        )
        if self.render_mode == "rgb_array":
            self._trace.record(self.product.decode(self._state)[0], float(cost[0]))
        self._state = int(nxt[0])
        info = {
            "action_mask": mask[0],
            "cost": float(cost[0]),
            "discount": float(disc[0]),
            "earned": bool(earned[0]),
            "round": bool(rnd[0]),
            "product_action": int(taken[0]),
        }
        return self._obs(self._state), float(rew[0]), bool(term[0]), bool(trunc[0]), info

    def action_masks(self) -> np.ndarray:
        """The mask of the current state as booleans (what sb3-contrib's MaskablePPO calls)."""
        return self._batch.masks()[0].astype(bool)

    def render(self) -> str | np.ndarray | None:
        """``"ansi"``: the current (s, l, q, T) and the MDP state's name as text;
        ``"rgb_array"``: an ``(h, w, 3)`` uint8 frame of the map (:mod:`ldgba_rl.render`) with
        the robot, its label and a red cross on every state where a move of this episode
        violated the task."""
        if self.render_mode is None:
            return None
        s, l, q, t = self.product.decode(self._state)
        if self.render_mode == "ansi":
            name = self.product.mdp.state_names[s]
            return f"x={self._state} s={s} ({name}) l={l} q={q} T={t:#b}"
        if self._renderer is None:
            from ldgba_rl.render import MapRenderer

            self._renderer = MapRenderer(self.product.mdp)
        label = self.product.mdp.labels(s)[l][0] if self.product.mdp.labels(s) else []
        tr = self._trace
        return self._renderer.frame(
            s,
            label,
            step=tr.steps,
            cost=tr.last_cost,
            total_cost=tr.total_cost,
            violations=tr.violations,
            automaton=f"q={q} T={t:#b}",
        )

    def __reduce__(self) -> tuple[Any, ...]:
        # A restored environment starts afresh: call reset() before stepping it.
        kwargs = {
            "random_start": self.random_start,
            "horizon": self.horizon,
            "observation": self.observation,
            "invalid_action": self.invalid_action,
            "render_mode": self.render_mode,
        }
        return (_restore, (ProductEnv, self.product, 1, kwargs))


class _Trace:
    """What an episode's frames show: steps taken, costs, the states where a move violated."""

    def __init__(self) -> None:
        self.steps = 0
        self.last_cost = 0.0
        self.total_cost = 0.0
        self.violations: list[int] = []

    def record(self, state: int, cost: float) -> None:
        self.steps += 1
        self.last_cost = cost
        self.total_cost += cost
        if cost > 0 and state not in self.violations:
            self.violations.append(state)


def _restore(cls: type, product: RelaxedProduct, num_envs: int, kwargs: dict[str, Any]) -> Any:
    # The product pickles itself (its one serialization, product/serial.rs).
    if cls is ProductEnv:
        return ProductEnv(product, **kwargs)
    return cls(product, num_envs, **kwargs)


class VectorProductEnv(VectorEnv[Any, Any, Any]):
    """`num_envs` :class:`ProductEnv` episodes stepped in one Rust call, with Gymnasium's
    next-step autoreset. ``reset(seed=s)`` seeds episode ``i`` with ``s + i``, so the batch
    equals ``SyncVectorEnv`` over single environments seeded the same way, step for step.
    ``infos`` holds arrays: ``action_mask`` (num_envs × actions, int8), ``cost``,
    ``discount``, ``earned``, ``round``, ``product_action`` (-1 where an episode restarted).
    """

    metadata: dict[str, Any] = {"autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        product: RelaxedProduct | None = None,
        num_envs: int = 1,
        *,
        scenario: str | Path | None = None,
        random_start: bool | None = None,
        horizon: int | None = None,
        observation: Observation = "discrete",
        invalid_action: InvalidAction = "wrap",
        render_mode: None = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError("VectorProductEnv does not render; render a ProductEnv instead")
        if num_envs < 1:
            raise ValueError(f"num_envs must be at least 1, not {num_envs}")
        product, horizon, random_start = _resolve(product, scenario, horizon, random_start)
        self.product = product
        self.num_envs = num_envs
        self.random_start = random_start
        self.horizon = horizon
        self.observation = observation
        self.invalid_action = invalid_action
        self._batch = EnvBatch(
            product,
            num_envs,
            random_start=random_start,
            horizon=horizon,
            invalid_action=invalid_action,
        )
        self.single_observation_space = _observation_space(
            product, self._batch.max_labels, observation
        )
        self.single_action_space = spaces.Discrete(self._batch.max_actions)
        self.observation_space = batch_space(self.single_observation_space, num_envs)
        self.action_space = batch_space(self.single_action_space, num_envs)
        self._bits = 1 << np.arange(product.num_acceptance_sets, dtype=np.int64)
        self._seeded = False

    def _obs(self, x: np.ndarray) -> Any:
        if self.observation == "discrete":
            return x
        parts = np.array([self.product.decode(int(v)) for v in x], dtype=np.int64)
        obs = {
            "s": parts[:, 0].copy(),
            "l": parts[:, 1].copy(),
            "q": parts[:, 2].copy(),
            "T": ((parts[:, 3:4] & self._bits) != 0).astype(np.int8),
        }
        if self.product.hard is not None:
            obs["h"] = np.array([self.product.hard_state(int(v)) for v in x], dtype=np.int64)
        return obs

    def reset(
        self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Restart every episode; `seed` is one int (episode i gets seed + i) or one per episode."""
        super().reset(seed=seed if isinstance(seed, int) or seed is None else None)
        if seed is None:
            if self._seeded:
                seeds: list[int | None] = [None] * self.num_envs
            else:
                base = int(self.np_random.integers(0, 2**63))
                seeds = [base + i for i in range(self.num_envs)]
        elif isinstance(seed, int):
            seeds = [seed + i for i in range(self.num_envs)]
        else:
            if len(seed) != self.num_envs:
                raise ValueError(f"expected {self.num_envs} seeds, got {len(seed)}")
            seeds = list(seed)
        self._seeded = True
        for i, s in enumerate(seeds):
            self._batch.reset(i, None if s is None else s % _SEED_MOD)
        return self._obs(self._batch.states()), {"action_mask": self._batch.masks()}

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict[str, Any]]:
        """Step every episode (restarting those that ended at the previous step)."""
        a = np.asarray(actions, dtype=np.int64).reshape(self.num_envs)
        nxt, rew, cost, disc, earned, rnd, term, trunc, taken, mask = self._batch.step(a)
        info: dict[str, Any] = {
            "action_mask": mask,
            "cost": cost,
            "discount": disc,
            "earned": earned,
            "round": rnd,
            "product_action": taken,
        }
        return self._obs(nxt), rew, term, trunc, info

    def __reduce__(self) -> tuple[Any, ...]:
        kwargs = {
            "random_start": self.random_start,
            "horizon": self.horizon,
            "observation": self.observation,
            "invalid_action": self.invalid_action,
        }
        return (_restore, (VectorProductEnv, self.product, self.num_envs, kwargs))


def discount_ceiling(product: RelaxedProduct) -> float:
    """The largest discount parameter of the product (``gamma``, ``gamma_b``): no move's
    discount exceeds it, whatever the reward mode, so it is a valid constant ``gamma`` for
    :class:`DiscountAsTermination` (a larger one is valid too: the termination draws absorb
    the difference)."""
    params = product.params
    return float(max(v for k, v in params.items()
                     if k.startswith("gamma") and isinstance(v, (int, float))))


class DiscountAsTermination(gym.Wrapper[Any, Any, Any, Any]):
    """Lets a learner with one constant discount `gamma` (Stable-Baselines3, most deep-RL
    code) optimise our objective E[Σ_t (Π_{k<t} γ_k) r_t], whose per-step discount γ_k is
    ``info["discount"]``: after a move of discount γ_k the episode terminates with
    probability 1 − γ_k / `gamma` (``info["discount_terminated"]`` says so).

    Surviving to step t then has probability Π_{k<t} γ_k / `gamma`, independently of the
    environment's own randomness, so for every policy the expected constant-`gamma` return
    E[Σ_t gamma^t r_t] of the wrapped environment equals our objective's, and both have the
    same optimal policies. `gamma` defaults to the largest per-step discount of the product,
    max(γ, γ_B); a move whose discount exceeds `gamma` raises ``ValueError``.
    """

    def __init__(self, env: gym.Env[Any, Any], gamma: float | None = None) -> None:
        super().__init__(env)
        top = discount_ceiling(env.unwrapped.product)  # type: ignore[attr-defined]
        self.gamma = float(top if gamma is None else gamma)
        if not 0 < self.gamma <= 1:
            raise ValueError(f"gamma must be in (0, 1], not {self.gamma}")
        self._kill: np.random.Generator | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment; `seed` also seeds the termination draws."""
        obs, info = self.env.reset(seed=seed, options=options)
        if seed is not None:
            self._kill = np.random.default_rng([seed % _SEED_MOD, 1])
        elif self._kill is None:
            self._kill = np.random.default_rng(int(self.env.np_random.integers(0, 2**63)))
        return obs, info

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """Step, then terminate with probability 1 − ``info["discount"]`` / `gamma`."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        disc = float(info["discount"])
        if disc > self.gamma * (1 + 1e-12):
            raise ValueError(f"a move has discount {disc} > gamma {self.gamma}")
        assert self._kill is not None, "call reset() before step()"
        killed = not terminated and bool(self._kill.random() >= disc / self.gamma)
        info["discount_terminated"] = killed
        return obs, float(reward), terminated or killed, truncated and not killed, info


if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="ldgba_rl.envs:ProductEnv",
        vector_entry_point="ldgba_rl.envs:VectorProductEnv",
    )
