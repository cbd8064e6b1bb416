"""Gymnasium integration beyond one environment: the vector entry point, envs from scenarios,
subprocess vector envs (forkserver), rgb_array frames and RecordVideo."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
pytest.importorskip("matplotlib")

from gymnasium.vector import AsyncVectorEnv, SyncVectorEnv  # noqa: E402

from learn_fixtures import PHI1, case1_mdp, corridor_product  # noqa: E402
from ldgba_rl import MDP, Automaton, RelaxedProduct, Scenario, scenarios  # noqa: E402
from ldgba_rl.envs import ENV_ID, ProductEnv, VectorProductEnv  # noqa: E402
from ldgba_rl.render import GRID_SIZE, REGION_SIZE  # noqa: E402


def _case1() -> RelaxedProduct:
    return RelaxedProduct(case1_mdp(), Automaton.from_ltl(PHI1))


def test_make_vec_uses_the_rust_vector_env() -> None:
    p = _case1()
    venv = gym.make_vec(
        ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", product=p, horizon=9
    )
    assert isinstance(venv, VectorProductEnv) and venv.num_envs == 4
    obs, info = venv.reset(seed=2)
    assert obs.shape == (4,) and info["action_mask"].shape[0] == 4
    ref = VectorProductEnv(p, 4, horizon=9)
    ref_obs, _ = ref.reset(seed=2)
    assert np.array_equal(obs, ref_obs)
    actions = np.arange(4) % venv.single_action_space.n
    assert np.array_equal(venv.step(actions)[1], ref.step(actions)[1])


def test_make_and_make_vec_from_a_scenario(tmp_path: Path) -> None:
    env = gym.make(ENV_ID, scenario="case1")
    assert env.unwrapped.horizon == 100 and env.unwrapped.random_start
    assert env.unwrapped.product.num_states > 0
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    copy = tmp_path / "mine.toml"
    copy.write_text(scenarios.path("case2").read_text(encoding="utf-8"), encoding="utf-8")
    by_path = gym.make(ENV_ID, scenario=str(copy), horizon=7, random_start=False)
    assert by_path.unwrapped.horizon == 7 and not by_path.unwrapped.random_start
    venv = gym.make_vec(ENV_ID, 2, vectorization_mode="vector_entry_point", scenario="case2")
    assert isinstance(venv, VectorProductEnv)
    assert venv.horizon == Scenario.from_toml(scenarios.path("case2")).train_params["horizon"]


def test_unknown_scenario_suggests_the_closest() -> None:
    with pytest.raises(FileNotFoundError, match="did you mean 'case1'"):
        gym.make(ENV_ID, scenario="cas1")
    with pytest.raises(ValueError, match="exactly one of product= and scenario="):
        ProductEnv()


def test_async_vector_env_with_forkserver() -> None:
    p = corridor_product()
    fns = [lambda: ProductEnv(p, horizon=6)] * 2
    async_env = AsyncVectorEnv(fns, context="forkserver")
    sync_env = SyncVectorEnv(fns)
    try:
        a_obs, _ = async_env.reset(seed=4)
        s_obs, _ = sync_env.reset(seed=4)
        assert np.array_equal(a_obs, s_obs)
        for t in range(12):
            actions = np.array([t % 2, (t + 1) % 2])
            a, s = async_env.step(actions), sync_env.step(actions)
            for x, y in zip(a[:4], s[:4]):
                assert np.array_equal(x, y)
    finally:
        async_env.close()
        sync_env.close()


def _frames(env: ProductEnv, steps: int) -> list[np.ndarray]:
    env.reset(seed=1)
    out = [env.render()]
    for t in range(steps):
        *_, term, trunc, _ = env.step(t % env.action_space.n)
        out.append(env.render())
        if term or trunc:
            break
    return out


def test_rgb_array_frames_of_a_grid_show_robot_and_violations() -> None:
    env = ProductEnv(_case1(), render_mode="rgb_array", horizon=40)
    frames = _frames(env, 40)
    w, h = GRID_SIZE
    assert all(f.shape == (h, w, 3) and f.dtype == np.uint8 for f in frames)
    assert not np.array_equal(frames[0], frames[-1])  # the robot moved
    assert env.unwrapped._trace.violations, "a fixed action cycle on case 1 violates G !obs"
    # A violation is drawn as a pure red cross.
    red = (frames[-1][..., 0] > 200) & (frames[-1][..., 1] < 40) & (frames[-1][..., 2] < 40)
    assert red.sum() > 20


@pytest.mark.parametrize("mdp", ["corridor", "office"])
def test_rgb_array_frames_of_region_graphs(mdp: str) -> None:
    if mdp == "office":
        p = RelaxedProduct(MDP.office(), Automaton.from_ltl("GF s0 & GF s12"))
    else:
        p = corridor_product()
    frames = _frames(ProductEnv(p, render_mode="rgb_array", horizon=10), 10)
    w, h = REGION_SIZE
    assert all(f.shape == (h, w, 3) and f.dtype == np.uint8 for f in frames)
    assert len({f.tobytes() for f in frames}) > 1


def test_record_video_writes_a_file(tmp_path: Path) -> None:
    pytest.importorskip("moviepy")
    from gymnasium.wrappers import RecordVideo

    env = gym.make(ENV_ID, product=_case1(), horizon=15, render_mode="rgb_array")
    env = RecordVideo(env, str(tmp_path / "videos"), episode_trigger=lambda e: True, disable_logger=True)
    env.reset(seed=0)
    for t in range(15):
        *_, term, trunc, _ = env.step(t % 3)
        if term or trunc:
            break
    env.close()
    videos = list((tmp_path / "videos").glob("*.mp4"))
    assert videos and videos[0].stat().st_size > 1000


def _returns(env: gym.Env, episodes: int, product_discount: bool) -> np.ndarray:
    """Per-episode returns of a fixed state-feedback policy: Σ Π_{k<t} γ_k r_t (our
    objective, `product_discount`) or Σ gamma^t r_t (a constant-γ learner's)."""
    gamma = getattr(env, "gamma", 1.0)
    out = np.empty(episodes)
    for e in range(episodes):
        obs, _ = env.reset(seed=e)
        total, weight, t = 0.0, 1.0, 0
        while True:
            obs, r, term, trunc, info = env.step(int(obs) % 2)
            total += (weight if product_discount else gamma**t) * r
            weight *= info["discount"]
            t += 1
            if term or trunc:
                break
        out[e] = total
    return out


def test_discount_as_termination_gives_our_objective_to_a_constant_gamma() -> None:
    from ldgba_rl.envs import DiscountAsTermination

    # Strong discounts so that the two discount schemes really differ.
    p = corridor_product(gamma=0.95, gamma_b=0.6)
    ours = _returns(ProductEnv(p, horizon=60), 3000, product_discount=True)
    wrapped = DiscountAsTermination(ProductEnv(p, horizon=60))
    assert wrapped.gamma == 0.95
    theirs = _returns(wrapped, 3000, product_discount=False)
    naive = _returns(ProductEnv(p, horizon=60), 3000, product_discount=False)
    se = np.hypot(ours.std(), theirs.std()) / np.sqrt(3000)
    assert abs(ours.mean() - theirs.mean()) < 4 * se
    # Without the wrapper a constant gamma = 0.95 measures something else.
    assert abs(ours.mean() - naive.mean()) > 8 * se
    with pytest.raises(ValueError, match="discount"):
        bad = DiscountAsTermination(ProductEnv(p, horizon=5), gamma=0.5)
        bad.reset(seed=0)
        for _ in range(5):
            bad.step(0)
