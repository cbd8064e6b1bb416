"""Gymnasium environments: the checker, seeding, masks, the vector batch, pickling."""

from __future__ import annotations

import copy
import pickle
import subprocess
import sys

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.vector import SyncVectorEnv  # noqa: E402

from learn_fixtures import PHI1, case1_mdp, corridor_product  # noqa: E402
from ldgba_rl import Automaton, RelaxedProduct  # noqa: E402
from ldgba_rl.envs import ENV_ID, ProductEnv, VectorProductEnv  # noqa: E402


@pytest.fixture(scope="module", params=["relaxed", "standard", "hard"])
def product(request: pytest.FixtureRequest) -> RelaxedProduct:
    if request.param == "hard":
        soft = Automaton.from_ltl("GF b1 & GF b2 & GF b3")
        return RelaxedProduct(case1_mdp(), soft=soft, hard="G !obs")
    return RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1), mode=request.param)


def _allowed(p: RelaxedProduct, x: int, n_actions: int) -> np.ndarray:
    _, length = p.row(x)
    mask = np.zeros(n_actions, dtype=np.int8)
    for u in range(length):
        if p.mode != "standard" or p.action_info(x, u)[3] == 0:
            mask[u] = 1
    return mask


@pytest.mark.parametrize("observation", ["discrete", "dict"])
def test_check_env_passes(product: RelaxedProduct, observation: str) -> None:
    # Through gymnasium.make so that the checker also renders with every render mode.
    env = gym.make(ENV_ID, product=product, horizon=50, observation=observation)
    check_env(env.unwrapped)


def test_import_ldgba_rl_does_not_import_gymnasium() -> None:
    code = "import sys, ldgba_rl; assert 'gymnasium' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True)


def test_product_copies_share_the_immutable_product() -> None:
    p = corridor_product()
    assert copy.copy(p) is p and copy.deepcopy({"product": p})["product"] is p


def test_registered_id_makes_the_env() -> None:
    env = gym.make(ENV_ID, product=corridor_product(), horizon=5)
    obs, info = env.reset(seed=1)
    assert env.observation_space.contains(obs)
    assert info["action_mask"].dtype == np.int8


def test_reset_seed_reproduces_the_episode(product: RelaxedProduct) -> None:
    env = ProductEnv(product, random_start=True, horizon=30)

    def episode(seed: int) -> list[tuple[int, float]]:
        obs, _ = env.reset(seed=seed)
        out = [(int(obs), 0.0)]
        for t in range(30):
            obs, r, term, trunc, _ = env.step(t % env.action_space.n)
            out.append((int(obs), r))
            if term or trunc:
                break
        return out

    assert episode(7) == episode(7)
    assert episode(7) != episode(8)


def test_mask_matches_the_product_rows(product: RelaxedProduct) -> None:
    env = ProductEnv(product, random_start=True, horizon=40)
    obs, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(200):
        mask = info["action_mask"]
        assert np.array_equal(mask, _allowed(product, int(obs), env.action_space.n))
        if not mask.any():
            assert product.mode == "standard"
            obs, info = env.reset()
            continue
        was_terminal = product.is_terminal(int(obs))
        obs, _, term, trunc, info = env.step(int(rng.choice(np.flatnonzero(mask))))
        # Episodes end in a standard product's sink, or on the move out of a state whose
        # label the hard task rejects.
        stuck = product.mode == "standard" and not info["action_mask"].any()
        assert term == (stuck or was_terminal)
        if term or trunc:
            obs, info = env.reset()


def test_info_carries_the_products_step() -> None:
    env = ProductEnv(corridor_product(), horizon=3)
    env.reset(seed=0)
    _, reward, _, _, info = env.step(0)
    assert set(info) >= {"action_mask", "cost", "discount", "earned", "round"}
    assert 0 < info["discount"] <= 1 and info["cost"] >= 0
    for _ in range(2):
        *_, truncated, _ = env.step(0)
    assert truncated


def test_dict_observation_decodes_the_state() -> None:
    p = corridor_product()
    env = ProductEnv(p, observation="dict")
    obs, _ = env.reset(seed=0)
    s, label, q, frontier = p.decode(env.unwrapped._state)
    assert (obs["s"], obs["l"], obs["q"]) == (s, label, q)
    assert sum(int(b) << k for k, b in enumerate(obs["T"])) == frontier


def test_invalid_action_raises_or_wraps() -> None:
    p = RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1), mode="standard")
    strict = ProductEnv(p, invalid_action="raise")
    _, info = strict.reset(seed=0)
    bad = int(np.flatnonzero(info["action_mask"] == 0)[0])
    with pytest.raises(ValueError, match="not a valid move"):
        strict.step(bad)
    with pytest.raises(ValueError, match="outside the action space"):
        strict.step(strict.action_space.n)
    wrap = ProductEnv(p)
    _, info = wrap.reset(seed=0)
    *_, info = wrap.step(bad)
    assert info["product_action"] != bad
    with pytest.raises(ValueError, match="invalid_action"):
        ProductEnv(p, invalid_action="ignore")


@pytest.mark.parametrize("observation", ["discrete", "dict"])
def test_pickle_round_trip(product: RelaxedProduct, observation: str) -> None:
    env = ProductEnv(product, random_start=True, horizon=20, observation=observation)
    clone = pickle.loads(pickle.dumps(env))
    assert clone.observation_space == env.observation_space
    assert clone.action_space == env.action_space
    for e in (env, clone):
        e.reset(seed=5)
    for t in range(20):
        a = t % env.action_space.n
        one, two = env.step(a), clone.step(a)
        assert str(one) == str(two)
    venv = VectorProductEnv(product, 3, horizon=4)
    assert pickle.loads(pickle.dumps(venv)).num_envs == 3


@pytest.mark.parametrize("observation", ["discrete", "dict"])
def test_vector_env_equals_single_envs(product: RelaxedProduct, observation: str) -> None:
    n, kw = 5, {"random_start": True, "horizon": 7, "observation": observation}
    batch = VectorProductEnv(product, n, **kw)
    sync = SyncVectorEnv([lambda: ProductEnv(product, **kw) for _ in range(n)])
    assert batch.single_observation_space == sync.single_observation_space
    obs_b, info_b = batch.reset(seed=11)
    obs_s, info_s = sync.reset(seed=11)
    rng = np.random.default_rng(1)
    for _ in range(40):
        if observation == "dict":
            assert obs_b.keys() == obs_s.keys()
            assert all(np.array_equal(obs_b[k], obs_s[k]) for k in obs_b)
        else:
            assert np.array_equal(obs_b, obs_s)
        assert np.array_equal(info_b["action_mask"], info_s["action_mask"])
        actions = rng.integers(0, batch.single_action_space.n, size=n)
        obs_b, r_b, te_b, tr_b, info_b = batch.step(actions)
        obs_s, r_s, te_s, tr_s, info_s = sync.step(actions)
        assert np.array_equal(r_b, r_s)
        assert np.array_equal(te_b, te_s) and np.array_equal(tr_b, tr_s)


def test_vector_env_spaces_and_errors() -> None:
    venv = VectorProductEnv(corridor_product(), 4, horizon=3, invalid_action="raise")
    obs, info = venv.reset(seed=0)
    assert venv.observation_space.contains(obs)
    assert info["action_mask"].shape == (4, venv.single_action_space.n)
    with pytest.raises(ValueError, match="expected 4 actions"):
        venv._batch.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(ValueError, match="episode 0"):
        venv.step(np.full(4, venv.single_action_space.n))


def test_a_sink_start_terminates_at_once() -> None:
    # Random starts on the obstacle begin in the standard product's rejecting sink.
    p = RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1), mode="standard")
    env = ProductEnv(p, random_start=True)
    for seed in range(2000):
        obs, info = env.reset(seed=seed)
        if not info["action_mask"].any():
            break
    else:
        pytest.fail("no random start in the sink")
    nxt, reward, terminated, truncated, info = env.step(0)
    assert (int(nxt), reward, terminated, truncated) == (int(obs), 0.0, True, False)
    assert info["product_action"] == -1
