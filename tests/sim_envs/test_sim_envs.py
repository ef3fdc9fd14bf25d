"""Contract tests of the sim_envs environments (interface, determinism, pixel tau, fuzz, experts)."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sim_envs
from sim_envs.experts import make_expert

ENV_IDS = list(sim_envs.ENV_IDS)
GOAL_REPRS = ["index", "pixel", "onehot"]


def make(env_id, **kwargs):
    return gym.make(env_id, **kwargs)


@pytest.mark.filterwarnings("ignore:.*maximum value is infinity")  # depth: Box(0, inf) by contract
@pytest.mark.parametrize("goal_repr", GOAL_REPRS)
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_check_env(env_id, goal_repr):
    env = make(env_id, goal_repr=goal_repr)
    check_env(env.unwrapped, skip_render_check=False)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_observation_contract(env_id):
    env = make(env_id, image_width=80, image_height=60)
    u = env.unwrapped
    obs, info = env.reset(seed=3)
    d = u.action_space.shape[0]
    assert obs["pixels"]["rgb"].shape == (60, 80, 3) and obs["pixels"]["rgb"].dtype == np.uint8
    assert obs["depth"].shape == (60, 80, 1) and obs["depth"].dtype == np.float32
    assert obs["agent_pos"].shape == (5 * d,)
    np.testing.assert_allclose(obs["agent_pos"], np.tile(u.ee_pos, 5))  # padded by repetition
    assert info["is_success"] is False and info["goal"] == u.goal
    assert env.metadata["render_fps"] == 10
    assert env.spec.max_episode_steps is not None
    obs2, *_ = env.step(env.action_space.high)
    np.testing.assert_allclose(obs2["agent_pos"][d:], obs["agent_pos"][:-d])  # newest first
    np.testing.assert_allclose(obs2["agent_pos"][:d], u.ee_pos)
    # Depth is metric: every visible surface lies between the camera and the floor.
    cam_height = u.data.cam_xpos[u._camera][2]
    assert 0.0 < obs2["depth"].min() and obs2["depth"].max() <= cam_height + 1e-3
    assert abs(obs2["depth"].max() - cam_height) < 1e-3  # the floor, parallel to the image plane
    assert np.array_equal(env.render(), obs2["pixels"]["rgb"])
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_goal_spaces(env_id):
    for goal_repr in GOAL_REPRS:
        env = make(env_id, goal_repr=goal_repr)
        u = env.unwrapped
        taus = np.stack([u.goal_param_of(g) for g in u.all_goals])
        assert taus.dtype == np.float32 and taus.shape[1] == len(u.goal_param_names)
        assert np.all(taus >= u.goal_space_low) and np.all(taus <= u.goal_space_high)
        assert len({t.tobytes() for t in taus}) == len(u.all_goals)
        if goal_repr == "index":
            assert np.array_equal(taus, np.array(u.all_goals, np.float32))
        if goal_repr == "onehot":
            assert np.array_equal(taus.sum(1), np.ones(len(u.all_goals)))
            assert not np.array_equal(taus, np.eye(len(u.all_goals)))  # a permutation, fixed by a constant
            assert np.array_equal(
                taus,
                np.stack([make(env_id, goal_repr="onehot").unwrapped.goal_param_of(g) for g in u.all_goals]),
            )
        env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_seed_determinism(env_id):
    def rollout():
        env = make(env_id, layout="shift")
        obs, _ = env.reset(seed=7)
        env.action_space.seed(7)
        frames = [obs]
        for _ in range(5):
            obs, *_ = env.step(env.action_space.sample())
            frames.append(obs)
        env.close()
        return frames

    a, b = rollout(), rollout()
    for oa, ob in zip(a, b, strict=True):
        assert np.array_equal(oa["pixels"]["rgb"], ob["pixels"]["rgb"])
        assert np.array_equal(oa["depth"], ob["depth"])
        assert np.array_equal(oa["agent_pos"], ob["agent_pos"])
        assert np.array_equal(oa["goal_param"], ob["goal_param"])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_goal_selection_and_descriptions(env_id):
    env = make(env_id, goals=["r0c0", (2, 2)], render_images=False)
    u = env.unwrapped
    seen = {env.reset(seed=s)[1]["goal"] for s in range(30)}
    assert seen == {(0, 0), (2, 2)}
    _, info = env.reset(seed=0, options={"goal": "1,2"})
    assert info["goal"] == (1, 2) == u.goal
    with pytest.raises(ValueError, match="valid goals are: r0c0"):
        env.reset(options={"goal": (7, 7)})
    with pytest.raises(ValueError, match="valid goals"):
        make(env_id, goals=["r9c9"])
    descriptions = [u.task_description(g) for g in u.all_goals]
    assert len(set(descriptions)) == len(u.all_goals)
    assert all(isinstance(s, str) and "row" in s and "column" in s for s in descriptions)
    env.close()


def _goal_pixels(env_id, u, goal):
    """Pixel mask of where the goal's centre region appears, found by rendering (segmentation + depth)."""
    seg, depth = u.segment()
    m = u.model
    r, c = goal
    if env_id == "sim_envs/Button2D-v0":
        return seg == m.geom(f"square_{r}{c}").id
    if env_id == "sim_envs/ButtonPanel-v0":
        cap = seg == m.geom(f"cap_{r}{c}").id
        top = depth[..., 0] <= depth[..., 0][cap].min() + 1e-4  # the cap's top face (parallel to the image)
        return cap & top
    # Peg: the hole opening = pixels deeper than the board's top face, within half a pitch of the goal.
    board_geoms = np.flatnonzero(m.geom_bodyid == m.body("targets").id)
    board_top_depth = np.median(depth[..., 0][np.isin(seg, board_geoms)])
    deeper = depth[..., 0] > board_top_depth + 2e-3
    tau = u.goal_param_of(goal)
    half = 0.5 * min(np.linalg.norm(u.goal_param_of(g) - tau) for g in u.all_goals if g != goal)
    vv, uu = np.mgrid[: deeper.shape[0], : deeper.shape[1]]
    return deeper & (np.abs(uu - tau[0]) < half) & (np.abs(vv - tau[1]) < half)


def _hide_ee(u):
    """Move the EE's geoms to a hidden geom group so they cannot occlude any goal."""
    ee_body = u.model.jnt_bodyid[u.model.joint("ee_x").id]
    u.model.geom_group[u.model.geom_bodyid == ee_body] = 5


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_pixel_tau_matches_rendered_goal(env_id):
    for layout in ["grid", "shift"]:
        env = make(env_id, goal_repr="pixel", layout=layout)
        u = env.unwrapped
        env.reset(seed=11)
        _hide_ee(u)
        for goal in u.all_goals:
            mask = _goal_pixels(env_id, u, goal)
            assert mask.sum() > 4, (goal, mask.sum())
            v, uu = np.nonzero(mask)
            centroid = np.array([uu.mean(), v.mean()])
            np.testing.assert_allclose(u.goal_param_of(goal), centroid, atol=1.0, err_msg=str(goal))
        env.close()


def _assert_peg_outside_board_or_in_hole(u):
    """The peg never passes into the board: its straight part only goes below the top face inside a hole
    (or beside the board), and no peg contact is deeper than the contact softness."""
    tol = 2.5e-3
    m, d = u.model, u.data
    tip = u.ee_pos
    outside = np.maximum(np.abs(tip[:2] - d.xpos[u._root][:2]) - u.board_half, 0.0)
    over_board = np.linalg.norm(outside) < u.peg_radius - tol  # the peg's footprint overlaps the board's
    if over_board and tip[2] < u.board_top - u.peg_radius - tol:  # below the rounded tip's own height
        offsets = np.array([u.goal_point(g)[:2] for g in u.all_goals]) - tip[:2]
        inside = np.max(np.abs(offsets), axis=1) <= u.hole_half - u.peg_radius + tol
        assert inside.any(), f"peg tip {tip} went into the board"
    peg = m.geom("peg").id
    for c in d.contact[: d.ncon]:
        if peg in (c.geom1, c.geom2):
            assert c.dist > -tol, f"peg penetrates {m.geom(c.geom1 + c.geom2 - peg).name} by {-c.dist} m"


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_random_action_fuzz(env_id):
    env = make(env_id, layout="shift", render_images=False)
    u = env.unwrapped
    rng = np.random.default_rng(0)
    for episode in range(3):
        env.reset(seed=episode)
        for t in range(300):
            scale = u.max_speed * rng.choice([1.0, 3.0, 100.0])
            action = np.sign(rng.uniform(-1, 1, u.action_space.shape)) * scale  # bang-bang, out of bounds
            if t % 50 == 7:
                action = np.full(u.action_space.shape, np.nan)
            obs, reward, terminated, truncated, info = u.step(action)
            assert np.all(np.isfinite(obs["agent_pos"])) and np.all(np.isfinite(u.data.qpos))
            assert isinstance(info["is_success"], bool)
            if env_id == "sim_envs/PegInsertion-v0":
                _assert_peg_outside_board_or_in_hole(u)
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_expert_success(env_id):
    env = make(env_id, render_images=False)
    expert = make_expert(env)
    u = env.unwrapped
    results = []
    for i, goal in enumerate(u.all_goals * 2):
        obs, info = env.reset(seed=1000 + i, options={"goal": goal})
        expert.reset()
        done = False
        while not done:
            obs, reward, terminated, truncated, info = env.step(expert.act(obs))
            done = terminated or truncated
        results.append(info["is_success"])
    assert np.mean(results) == 1.0, [g for g, ok in zip(u.all_goals * 2, results, strict=True) if not ok]
    env.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_expert_is_deterministic_per_seed(env_id):
    def demo():
        env = make(env_id, render_images=False)
        expert = make_expert(env)
        obs, _ = env.reset(seed=5)
        expert.reset()
        actions = []
        for _ in range(10):
            actions.append(expert.act(obs))
            obs, *_ = env.step(actions[-1])
        env.close()
        return np.stack(actions)

    assert np.array_equal(demo(), demo())


@pytest.mark.parametrize("layout", ["grid", "shift", "column", "scramble", "clump"])
@pytest.mark.parametrize("visual", ["buttons", "ducks"])
@pytest.mark.parametrize("env_id", ["sim_envs/Button2D-v0", "sim_envs/ButtonPanel-v0"])
def test_button_layouts_and_visuals(env_id, layout, visual):
    """Every arrangement renders, keeps goals apart in the image, and the expert still succeeds on it."""
    env = make(env_id, layout=layout, visual=visual, goal_repr="pixel")
    u = env.unwrapped
    obs, _ = env.reset(seed=0, options={"goal": (2, 1)})
    assert obs["pixels"]["rgb"].std() > 0
    taus = np.stack([u.goal_param_of(g) for g in u.all_goals])
    gaps = np.linalg.norm(taus[:, None] - taus[None], axis=-1) + 1e3 * np.eye(len(taus))
    assert gaps.min() > 3.0  # pixels
    expert = make_expert(env)
    expert.reset()
    for _ in range(env.spec.max_episode_steps):
        obs, _, terminated, truncated, info = env.step(expert.act(obs))
        if terminated or truncated:
            break
    assert info["is_success"]
    env.close()


def test_button_panel_full_panel_goals():
    env = make("sim_envs/ButtonPanel-v0", full_panel=True, goal_repr="onehot", render_images=False)
    u = env.unwrapped
    assert len(u.all_goals) == 16 and u.goal_param_of((3, 3)).shape == (16,)
    assert len(make("sim_envs/ButtonPanel-v0").unwrapped.all_goals) == 9
    env.close()


def test_forkserver_vector_env():
    """LeRobot evaluates in forkserver workers: each one imports sim_envs and builds its own EGL renderer."""
    envs = gym.vector.AsyncVectorEnv(
        [lambda: gym.make("sim_envs:sim_envs/ButtonPanel-v0", image_width=32, image_height=24)] * 2,
        context="forkserver",
    )
    try:
        obs, info = envs.reset(seed=[0, 1])
        assert obs["pixels"]["rgb"].shape == (2, 24, 32, 3) and obs["pixels"]["rgb"].std() > 0
        obs, *_, info = envs.step(np.zeros((2, 3), np.float32))
        assert obs["depth"].shape == (2, 24, 32, 1) and "is_success" in info
    finally:
        envs.close()


def test_unsupported_options_raise():
    with pytest.raises(ValueError, match="layout"):
        make("sim_envs/Button2D-v0", layout="spiral")
    with pytest.raises(ValueError, match="goal_repr"):
        make("sim_envs/Button2D-v0", goal_repr="words")
    with pytest.raises(ValueError, match="valid layouts are: grid, shift"):
        make("sim_envs/PegInsertion-v0", layout="column")
    with pytest.raises(ValueError, match="visual"):
        make("sim_envs/PegInsertion-v0", visual="ducks")
