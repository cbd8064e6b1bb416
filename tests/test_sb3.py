"""Stable-Baselines3 on our products: the Rust-stepped ``ProductVecEnv``, its free moves,
discount terminations, the exact greedy policy of a model, and (slow) PPO learning case 2."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import PPO  # noqa: E402

import ldgba_rl as L  # noqa: E402
from learn_fixtures import corridor_product  # noqa: E402
from ldgba_rl.sb3 import ExactCheckpoints, ProductVecEnv, greedy_policy, move_table  # noqa: E402


def test_free_moves_cost_nothing_where_a_free_move_exists() -> None:
    env = ProductVecEnv(scenario="case2", num_envs=64, horizon=50, moves="free", seed=3)
    p = env.product
    assert env.action_space.n == 5  # the unicycle's five actions, each with its one free edge
    for x in range(0, p.num_states, 37):
        costs = [p.action_info(x, int(u))[3] for u in env.moves[x]]
        free = [u for u in range(p.row(x)[1]) if p.action_info(x, u)[3] == 0]
        assert (max(costs) == 0) == bool(free)
    has_free = np.array([any(p.action_info(x, u)[3] == 0 for u in range(p.row(x)[1]))
                         for x in range(p.num_states)])
    env.reset()
    rng = np.random.default_rng(0)
    costly = free_steps = 0
    for _ in range(200):
        before = has_free[env._batch.states()]
        _, _, _, infos = env.step(rng.integers(0, 5, size=64))
        costly += sum(info["cost"] > 0 for info, ok in zip(infos, before) if ok)
        free_steps += int(before.sum())
    assert free_steps > 5000 and costly == 0
    all_moves = move_table(p, 40, "all")
    assert np.array_equal(all_moves[0], np.arange(40))


def test_discount_terminations_happen_at_rate_one_minus_gamma_ratio() -> None:
    p = corridor_product(gamma=0.95, gamma_b=0.6)
    env = ProductVecEnv(p, num_envs=256, horizon=1000, seed=0)
    assert env.gamma == 0.95
    env.reset()
    rng = np.random.default_rng(1)
    earned = killed = 0
    for _ in range(400):
        _, _, done, infos = env.step(rng.integers(0, env.action_space.n, size=256))
        for info in infos:
            if info["earned"]:
                earned += 1
                killed += info.get("discount_terminated", False)
    assert earned > 1000
    rate, expected = killed / earned, 1 - 0.6 / 0.95
    assert abs(rate - expected) < 4 * np.sqrt(expected * (1 - expected) / earned)
    off = ProductVecEnv(p, num_envs=8, horizon=3, discount_termination=False, seed=0)
    off.reset()
    dones = [off.step(np.zeros(8, dtype=np.int64))[2] for _ in range(3)]
    assert not dones[0].any() and not dones[1].any() and dones[2].all()


def test_factored_observations_are_the_dict_observation_one_hot() -> None:
    from ldgba_rl.envs import ProductEnv

    p = L.Scenario.from_toml(L.scenarios.path("case3a_hard")).product()
    env = ProductVecEnv(p, num_envs=1)
    single = ProductEnv(p, observation="dict")
    sizes = [p.num_mdp_states, single._batch.max_labels, p.num_automaton_states,
             p.num_hard_states]
    for x in range(0, p.num_states, max(1, p.num_states // 50)):
        single._state = x
        d = single._obs(x)
        ones = np.cumsum([0, *sizes[:-1]]) + np.array([d["s"], d["l"], d["q"], d["h"]])
        row = env.observe(np.array([x]))[0]
        assert row.shape == (sum(sizes) + p.num_acceptance_sets,)
        assert np.flatnonzero(row[: sum(sizes)]).tolist() == ones.tolist()
        assert row[sum(sizes):].tolist() == d["T"].tolist()
    hot = ProductVecEnv(p, num_envs=1, features="onehot").observe(np.array([3, 0]))
    assert hot.shape == (2, p.num_states) and hot[0, 3] == 1 and hot.sum() == 2


def test_seeded_resets_repeat_and_masks_mark_distinct_moves() -> None:
    a = ProductVecEnv(scenario="case1", num_envs=4, seed=7)
    b = ProductVecEnv(scenario="case1", num_envs=4, seed=7)
    assert np.array_equal(a.reset(), b.reset())
    acts = np.array([0, 1, 2, 3])
    assert np.array_equal(a.step(acts)[0], b.step(acts)[0])
    assert a.env_method("action_masks")[0].shape == (a.action_space.n,)
    assert a.masks.all()  # relaxed product, all moves: every row index is a move
    corridor = ProductVecEnv(corridor_product(), num_envs=1, moves="free")
    assert corridor.masks.sum(axis=1).min() >= 1
    with pytest.raises(ValueError, match="actions must be in"):
        a.step(np.array([0, 0, 0, 99]))


def test_ppo_runs_on_the_vec_env_and_its_greedy_policy_is_evaluated_exactly() -> None:
    import torch

    torch.set_num_threads(1)
    env = ProductVecEnv(scenario="case2", num_envs=8, horizon=50, moves="free", seed=0)
    model = PPO("MlpPolicy", env, gamma=env.gamma, n_steps=32, batch_size=64, n_epochs=1,
                seed=0, device="cpu")
    checks = ExactCheckpoints(env, every=256)
    model.learn(total_timesteps=512, callback=checks)
    assert [h[0] for h in checks.history] == [256, 512]
    policy = greedy_policy(model, env)
    assert policy.product == env.product
    ev = L.evaluate(env.product, policy)
    assert ev.p_exact == checks.history[-1][2]
    # Every greedy action is a free move where the state has one.
    p = env.product
    for x in range(0, p.num_states, 11):
        free = any(p.action_info(x, u)[3] == 0 for u in range(p.row(x)[1]))
        assert not free or p.action_info(x, int(policy.actions[x]))[3] == 0


def test_maskable_ppo_gets_the_masks_and_its_greedy_policy_respects_them() -> None:
    contrib = pytest.importorskip("sb3_contrib")
    env = ProductVecEnv(corridor_product(), num_envs=4, horizon=20, moves="free", seed=0)
    assert env.has_attr("action_masks")
    model = contrib.MaskablePPO("MlpPolicy", env, gamma=env.gamma, n_steps=16, batch_size=32,
                                n_epochs=1, seed=0, device="cpu")
    model.learn(total_timesteps=64)
    policy = greedy_policy(model, env)
    p = env.product
    free = move_table(p, env.moves.shape[1], "free")
    for x in range(p.num_states):
        assert int(policy.actions[x]) in set(free[x].tolist())
    assert 0.0 <= L.evaluate(p, policy).p_exact <= 1.0


@pytest.mark.slow
def test_ppo_learns_case2_to_exact_satisfaction() -> None:
    import torch

    torch.set_num_threads(1)
    env = ProductVecEnv(scenario="case2", num_envs=32, horizon=200, moves="free", seed=0)
    model = PPO("MlpPolicy", env, gamma=env.gamma, n_steps=256, batch_size=1024, n_epochs=4,
                ent_coef=0.01, learning_rate=3e-4, policy_kwargs={"net_arch": [256, 256]},
                seed=0, device="cpu")
    checks = ExactCheckpoints(env, every=15_000, target=0.99)
    model.learn(total_timesteps=1_000_000, callback=checks)
    steps, _, p_exact, _ = checks.history[-1]
    assert p_exact >= 0.99, checks.history
    assert L.evaluate(env.product, greedy_policy(model, env)).p_exact >= 0.99
