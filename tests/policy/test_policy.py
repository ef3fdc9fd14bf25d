"""The ParamSkill policy inside LeRobot's factory, processors and checkpoints."""

import copy

import pytest
import torch
from conftest import GOAL_HIGH, GOAL_LOW, REPO_ID, build_dataset
from lerobot.configs.types import FeatureType, PolicyFeature
from lerobot.datasets import LeRobotDataset, LeRobotDatasetMetadata
from lerobot.policies.factory import (
    get_policy_class,
    make_policy,
    make_policy_config,
    make_pre_post_processors,
)

from lerobot_paramskill.configuration_paramskill import ParamSkillConfig
from lerobot_paramskill.modeling_paramskill import ParamSkillPolicy, SpatialSoftmax
from lerobot_paramskill.optim import NovoGradConfig

LOSS_KEYS = ("l1_loss", "l2_loss", "arccos_loss", "aux_loss")


def _policy_and_processors(root, **config_kwargs):
    meta = LeRobotDatasetMetadata(REPO_ID, root=root)
    cfg = make_policy_config("paramskill", device="cpu", push_to_hub=False, **config_kwargs)
    policy = make_policy(cfg, ds_meta=meta)
    pre, post = make_pre_post_processors(cfg, dataset_stats=meta.stats)
    return policy, pre, post, meta


def _manual_policy(d=3, k=2, use_depth=True, stats=None, **kwargs) -> ParamSkillPolicy:
    inputs = {
        "observation.images.rgb": PolicyFeature(FeatureType.VISUAL, (3, 120, 160)),
        "observation.state": PolicyFeature(FeatureType.STATE, (5 * d,)),
        "observation.goal_param": PolicyFeature(FeatureType.STATE, (k,)),
    }
    if use_depth:
        inputs["observation.images.depth"] = PolicyFeature(FeatureType.VISUAL, (1, 120, 160))
    kwargs.setdefault("goal_low", [0.0] * k)
    kwargs.setdefault("goal_high", [1.0] * k)
    cfg = ParamSkillConfig(
        device="cpu",
        use_depth=use_depth,
        input_features=inputs,
        output_features={"action": PolicyFeature(FeatureType.ACTION, (d,))},
        **kwargs,
    )
    return ParamSkillPolicy(cfg, dataset_stats=stats)


def _synthetic_batch(b=4, d=3, k=2, seed=0, depth=True) -> dict:
    g = torch.Generator().manual_seed(seed)
    batch = {
        "observation.images.rgb": torch.rand(b, 3, 120, 160, generator=g),
        "observation.state": torch.randn(b, 5 * d, generator=g),
        "observation.goal_param": torch.randint(0, 2, (b, k), generator=g).float(),
        "action": torch.randn(b, d, generator=g),
        "final_ee_pos": torch.randn(b, d, generator=g),
    }
    if depth:
        batch["observation.images.depth"] = 300 + 700 * torch.rand(b, 1, 120, 160, generator=g)
    return batch


def _assert_finite_grads(policy):
    grads = [p.grad for p in policy.parameters() if p.requires_grad]
    assert grads and all(g is not None and torch.isfinite(g).all() for g in grads)


# ------------------------------------------------------------------------------------------------------


def test_forward_backward_on_dataset_batch(dataset_root, raw_batch):
    policy, pre, _, _ = _policy_and_processors(dataset_root)
    batch = pre(copy.copy(raw_batch))
    assert torch.equal(batch["final_ee_pos"], raw_batch["final_ee_pos"])  # aux target survives
    policy.train()
    loss, info = policy.forward(batch)
    assert loss.ndim == 0 and torch.isfinite(loss)
    assert all(isinstance(info[k], float) for k in LOSS_KEYS)
    loss.backward()
    _assert_finite_grads(policy)
    per_sample, _ = policy.forward(batch, reduction="none")
    assert per_sample.shape == (8,)


def test_loss_terms_finite_with_zero_velocity_targets_and_predictions():
    policy = _manual_policy()  # identity stats: normalised == physical velocities
    policy.train()
    batch = _synthetic_batch()
    batch["action"] = torch.zeros_like(batch["action"])
    loss, info = policy.forward(batch)
    assert all(torch.isfinite(torch.tensor(info[k])) for k in LOSS_KEYS)
    assert info["arccos_loss"] == 0.0 and info["arccos_valid_frac"] == 0.0  # direction undefined: masked
    loss.backward()
    _assert_finite_grads(policy)

    # Zero *prediction* too (output layer zeroed), half the targets moving.
    policy.zero_grad()
    out = policy.model.control[-1]
    with torch.no_grad():
        out.weight.zero_()
        out.bias.zero_()
    batch["action"][:2] = torch.tensor([0.1, 0.0, 0.0])
    pred = policy._run(batch)[0]
    assert torch.count_nonzero(pred) == 0
    loss, info = policy.forward(batch)
    assert all(torch.isfinite(torch.tensor(info[k])) for k in LOSS_KEYS)
    loss.backward()
    _assert_finite_grads(policy)


def test_arccos_term_gradients_at_zero_and_parallel():
    policy = _manual_policy()
    pred = torch.tensor([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [-1.0, 0.0, 0.0]])
    target = torch.tensor([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    pred.requires_grad_(True)
    angle, valid = policy._arccos(pred, target)
    assert valid.tolist() == [False, True, False, True]
    assert angle[1] < 1e-2 and abs(angle[3] - torch.pi) < 1e-2
    angle.sum().backward()
    assert torch.isfinite(pred.grad).all()


def test_save_pretrained_from_pretrained_bit_identical(dataset_root, raw_batch, tmp_path):
    policy, pre, post, _ = _policy_and_processors(dataset_root)
    policy.eval()
    batch = pre(copy.copy(raw_batch))
    expected = policy.select_action(batch)
    expected_loss, _ = policy.forward(batch)
    policy.save_pretrained(tmp_path)
    pre.save_pretrained(tmp_path)
    post.save_pretrained(tmp_path)

    loaded = ParamSkillPolicy.from_pretrained(tmp_path)
    assert loaded.config.goal_low == GOAL_LOW and loaded.config.goal_high == GOAL_HIGH
    pre2, post2 = make_pre_post_processors(loaded.config, pretrained_path=str(tmp_path))
    batch2 = pre2(copy.copy(raw_batch))
    for key in batch:
        if isinstance(batch[key], torch.Tensor):
            assert torch.equal(batch[key], batch2[key]), key
    assert torch.equal(loaded.select_action(batch2), expected)
    assert torch.equal(loaded.forward(batch2)[0], expected_loss)
    assert torch.equal(post2(expected), post(expected))
    sd, sd2 = policy.state_dict(), loaded.state_dict()
    assert sd.keys() == sd2.keys() and all(torch.equal(sd[k], sd2[k]) for k in sd)
    for a, b in zip(pre.steps + post.steps, pre2.steps + post2.steps, strict=True):
        assert type(a) is type(b)
        assert a.get_config() == b.get_config() if hasattr(a, "get_config") else True
        if hasattr(a, "state_dict"):
            sa, sb = a.state_dict(), b.state_dict()
            assert sa.keys() == sb.keys() and all(torch.equal(sa[k], sb[k]) for k in sa)


def test_make_policy_reads_goal_space_from_metadata(dataset_root):
    policy, pre, post, _ = _policy_and_processors(dataset_root)
    assert isinstance(policy, get_policy_class("paramskill"))
    assert policy.config.goal_low == GOAL_LOW and policy.config.goal_high == GOAL_HIGH
    names = [type(s).__name__ for s in pre.steps]
    assert names == [
        "RenameObservationsProcessorStep",
        "AddBatchDimensionProcessorStep",
        "DeviceProcessorStep",
        "NormalizerProcessorStep",
    ]
    # Explicit bounds win over the metadata.
    policy2, _, _, _ = _policy_and_processors(dataset_root, goal_low=[0.0, 0.0], goal_high=[4.0, 4.0])
    assert policy2.config.goal_high == [4.0, 4.0]


def test_missing_goal_space_raises_with_cli_hint(tmp_path):
    root = build_dataset(
        tmp_path / "nogs", goals=[(0, 0)], episodes_per_goal=1, frames=3, write_goal_space=False
    )
    meta = LeRobotDatasetMetadata(REPO_ID, root=root)
    with pytest.raises(ValueError, match="--policy.goal_low"):
        make_policy(make_policy_config("paramskill", device="cpu"), ds_meta=meta)
    # The ablated baseline needs no goal space.
    policy = make_policy(make_policy_config("paramskill", device="cpu", use_goal=False), ds_meta=meta)
    assert policy.config.goal_low is None


@pytest.mark.parametrize(("d", "k", "use_depth"), [(3, 2, True), (2, 9, False), (3, 16, True)])
@pytest.mark.parametrize("b", [1, 5])
def test_select_action_shape(d, k, use_depth, b):
    policy = _manual_policy(d=d, k=k, use_depth=use_depth)
    batch = _synthetic_batch(b=b, d=d, k=k, depth=use_depth)
    del batch["final_ee_pos"], batch["action"]  # inference never sees dataset-only keys
    action = policy.select_action(batch)
    assert action.shape == (b, d) and torch.isfinite(action).all()
    assert policy.predict_action_chunk(batch).shape == (b, 1, d)


def test_ablation_ignores_tau():
    policy = _manual_policy(use_goal=False)
    batch = _synthetic_batch(b=3)
    other = dict(batch, **{"observation.goal_param": batch["observation.goal_param"] + 7.0})
    assert torch.equal(policy.select_action(batch), policy.select_action(other))
    assert torch.equal(policy.forward(batch)[0], policy.forward(other)[0])
    no_goal = {k: v for k, v in batch.items() if k != "observation.goal_param"}
    assert torch.equal(policy.select_action(batch), policy.select_action(no_goal))
    # ...whereas the goal-conditioned policy does react to tau.
    conditioned = _manual_policy(output_init_std=0.5)
    assert not torch.equal(conditioned.select_action(batch), conditioned.select_action(other))


def test_aux_without_goal_still_conditions_control():
    policy = _manual_policy(aux_use_goal=False, output_init_std=0.5)
    batch = _synthetic_batch(b=2)
    other = dict(batch, **{"observation.goal_param": 1 - batch["observation.goal_param"]})
    rgb, depth, state = (
        batch["observation.images.rgb"],
        batch["observation.images.depth"],
        batch["observation.state"],
    )
    _, aux, _ = policy.model(rgb, depth, state, batch["observation.goal_param"])
    _, aux2, _ = policy.model(rgb, depth, state, other["observation.goal_param"])
    assert torch.equal(aux, aux2)
    assert not torch.equal(policy.select_action(batch), policy.select_action(other))


@pytest.mark.parametrize(("row", "col"), [(0, 0), (3, 10), (6, 2), (6, 10), (1, 7)])
def test_spatial_softmax_single_bright_pixel_gives_its_coordinates(row, col):
    h, w = 7, 11  # non-square so a swapped x/y grid cannot pass
    softmax = SpatialSoftmax(h, w, temperature=1.0, learnable=False)
    feats = torch.zeros(1, 2, h, w)
    feats[0, 0, row, col] = 1000.0
    feats[0, 1, h - 1 - row, w - 1 - col] = 1000.0
    points = softmax(feats)
    x, y = -1 + 2 * col / (w - 1), -1 + 2 * row / (h - 1)
    torch.testing.assert_close(points, torch.tensor([[x, y, -x, -y]]), atol=1e-5, rtol=0)


def test_unseen_goal_stays_bounded_when_a_tau_dim_is_constant_on_the_subset(row_subset_root):
    policy, pre, _, meta = _policy_and_processors(row_subset_root)
    assert float(meta.stats["observation.goal_param"]["std"][0]) < 1e-6  # row constant on the subset
    ds = LeRobotDataset(REPO_ID, root=row_subset_root)
    raw = next(iter(torch.utils.data.DataLoader(ds, batch_size=4)))
    raw["observation.goal_param"] = torch.tensor([[2.0, 2.0], [2.0, 0.0], [1.0, 1.0], [0.0, 0.0]])
    batch = pre(raw)
    assert torch.equal(batch["observation.goal_param"], raw["observation.goal_param"])  # not normalised
    tau = policy.model.normalize_goal(batch["observation.goal_param"])
    assert tau.abs().max() <= 1.0
    torch.testing.assert_close(tau[0], torch.tensor([1.0, 1.0]))
    action = policy.select_action(batch)
    assert torch.isfinite(action).all() and action.abs().max() < 10


def test_tau_not_normalised_after_lerobot_train_style_overrides(row_subset_root, tmp_path):
    """Fine-tuning: lerobot-train rebuilds the normalizer with dataset stats and features overrides."""
    policy, pre, post, meta = _policy_and_processors(row_subset_root)
    pre.save_pretrained(tmp_path)
    post.save_pretrained(tmp_path)
    overrides = {
        "device_processor": {"device": "cpu"},
        "normalizer_processor": {
            "stats": meta.stats,
            "features": {**policy.config.input_features, **policy.config.output_features},
            "norm_map": policy.config.normalization_mapping,
        },
        "rename_observations_processor": {"rename_map": {}},
    }
    pre2, _ = make_pre_post_processors(
        policy.config, pretrained_path=str(tmp_path), preprocessor_overrides=overrides
    )
    raw = {
        "observation.images.rgb": torch.rand(1, 3, 120, 160),
        "observation.images.depth": torch.full((1, 1, 120, 160), 530.0),
        "observation.state": torch.zeros(1, 15),
        "observation.goal_param": torch.tensor([[2.0, 2.0]]),
        "final_ee_pos": torch.zeros(1, 3),
    }
    out = pre2(dict(raw))
    assert torch.equal(out["observation.goal_param"], raw["observation.goal_param"])
    assert torch.equal(out["final_ee_pos"], raw["final_ee_pos"])
    assert not torch.equal(out["observation.state"], raw["observation.state"])  # state is normalised


def test_config_validation_names_the_field():
    with pytest.raises(ValueError, match="vision_preset"):
        ParamSkillConfig(device="cpu", vision_preset="huge")
    with pytest.raises(ValueError, match="loss_preset"):
        ParamSkillConfig(device="cpu", loss_preset="nope")
    with pytest.raises(ValueError, match="`conv_strides`"):
        ParamSkillConfig(device="cpu", conv_channels=[8, 8], conv_strides=[1])
    with pytest.raises(ValueError, match="goal_high"):
        ParamSkillConfig(device="cpu", goal_low=[0.0, 1.0], goal_high=[1.0, 0.0])
    with pytest.raises(ValueError, match="arccos_eps"):
        ParamSkillConfig(device="cpu", arccos_eps=0.0)
    with pytest.raises(ValueError, match="lr_schedule"):
        ParamSkillConfig(device="cpu", lr_schedule="linear")
    no_depth = ParamSkillConfig(
        device="cpu",
        goal_low=[0, 0],
        goal_high=[1, 1],
        input_features={
            "observation.images.rgb": PolicyFeature(FeatureType.VISUAL, (3, 8, 8)),
            "observation.state": PolicyFeature(FeatureType.STATE, (15,)),
            "observation.goal_param": PolicyFeature(FeatureType.STATE, (2,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (3,))},
    )
    with pytest.raises(ValueError, match="use_depth=false"):
        no_depth.validate_features()


def test_presets():
    cpu, paper = ParamSkillConfig(device="cpu"), ParamSkillConfig(device="cpu", vision_preset="paper")
    assert paper.image_size == [120, 160] and paper.rgb_channels == 64 and paper.depth_channels == 16
    assert paper.first_kernel == 7 and paper.fuse_channels == 32 and paper.conv_channels == [32, 32]
    assert cpu.image_size == [60, 80]
    assert (cpu.l1_weight, cpu.l2_weight, cpu.arccos_weight, cpu.aux_weight) == (1.0, 0.01, 0.005, 1.0)
    peg = ParamSkillConfig(device="cpu", loss_preset="peg", aux_weight=0.5)
    assert (peg.l1_weight, peg.l2_weight, peg.arccos_weight, peg.aux_weight) == (1.0, 1.0, 10.0, 0.5)
    assert cpu.observation_delta_indices is None and cpu.reward_delta_indices is None
    assert cpu.action_delta_indices is None and cpu.get_scheduler_preset() is None
    opt = cpu.get_optimizer_preset()
    assert isinstance(opt, NovoGradConfig) and opt.type == "novograd" and opt.lr == 5e-4


def test_cosine_schedule_warms_up_then_decays_to_zero_at_the_last_step():
    config = ParamSkillConfig(device="cpu", lr_schedule="cosine", lr_warmup_steps=10, optimizer_lr=1e-3)
    policy = _manual_policy()
    optimizer = config.get_optimizer_preset().build(policy.get_optim_params())
    scheduler = config.get_scheduler_preset().build(optimizer, num_training_steps=100)
    lrs = []
    for _ in range(100):
        lrs.append(optimizer.param_groups[0]["lr"])
        optimizer.step()
        scheduler.step()
    assert lrs[0] == 0.0 and lrs[10] == pytest.approx(1e-3)
    assert all(a >= b for a, b in zip(lrs[10:], lrs[11:], strict=False))
    assert lrs[-1] < 1e-6


def test_novograd_preset_trains():
    policy = _manual_policy(output_init_std=0.1)
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    assert type(optimizer).__name__ == "NovoGrad"
    batch = _synthetic_batch(b=16)
    first = None
    for _ in range(30):
        loss, _ = policy.forward(batch)
        first = first if first is not None else loss.item()
        optimizer.zero_grad()
        loss.backward()
        optimizer.step()
    assert loss.item() < first


def test_novograd_state_round_trips_through_lerobot_checkpoint_io(tmp_path):
    """`lerobot-train --resume=true` reloads the optimizer into a fresh one with the same param-group keys."""
    from lerobot.optim.optimizers import load_optimizer_state, save_optimizer_state

    policy = _manual_policy()
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    loss, _ = policy.forward(_synthetic_batch())
    loss.backward()
    optimizer.step()
    save_optimizer_state(optimizer, tmp_path)
    fresh = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    fresh = load_optimizer_state(fresh, tmp_path)
    assert fresh.param_groups[0]["step"] == 1
    saved, loaded = optimizer.state_dict()["state"], fresh.state_dict()["state"]
    assert saved.keys() == loaded.keys()
    for i in saved:
        assert all(torch.equal(saved[i][k], loaded[i][k]) for k in saved[i])


def test_single_unbatched_observation_through_processors(dataset_root):
    """A robot loop hands one unbatched observation; LeRobot's to_batch_processor leaves tau 1-D."""
    policy, pre, post, _ = _policy_and_processors(dataset_root)
    obs = {
        "observation.images.rgb": torch.rand(3, 120, 160),
        "observation.images.depth": torch.full((1, 120, 160), 530.0),
        "observation.state": torch.zeros(15),
        "observation.goal_param": torch.tensor([1.0, 1.0]),
    }
    action = post(policy.select_action(pre(obs)))
    assert action.shape == (1, 3) and torch.isfinite(action).all()


def _model_inputs(batch: dict) -> tuple:
    return tuple(batch[f"observation.{k}"] for k in ("images.rgb", "images.depth", "state", "goal_param"))


def test_goal_relative_control_is_translation_invariant():
    """With control_relative_goal, moving the EE history and the predicted target together changes nothing."""
    policy = _manual_policy(control_relative_goal=True, aux_goal_skip=True, output_init_std=0.5)
    batch = _synthetic_batch(b=3)
    rgb, depth, _, goal = _model_inputs(batch)
    velocity, aux, _ = policy.model(rgb, depth, batch["observation.state"], goal)
    shift = torch.tensor([0.3, -0.2, 0.1])
    with torch.no_grad():
        policy.model.aux_goal_skip.bias += shift
    moved_velocity, moved_aux, _ = policy.model(
        rgb, depth, batch["observation.state"] + shift.repeat(5), goal
    )
    torch.testing.assert_close(moved_aux, aux + shift)
    torch.testing.assert_close(moved_velocity, velocity)
    # The paper's control module sees absolute positions and does move.
    paper = _manual_policy(aux_goal_skip=True, output_init_std=0.5)
    before, _, _ = paper.model(rgb, depth, batch["observation.state"], goal)
    after, _, _ = paper.model(rgb, depth, batch["observation.state"] + shift.repeat(5), goal)
    assert not torch.allclose(before, after)


def test_image_goal_map_reads_tau_and_the_end_effector_through_one_image_map():
    policy = _manual_policy(control_relative_goal=True, image_goal_map=True, output_init_std=0.5)
    model = policy.model
    assert model.aux is None and model.aux_goal_skip is None
    batch = _synthetic_batch(b=2)
    rgb, depth, state, goal = _model_inputs(batch)
    velocity, aux, located = model(rgb, depth, state, goal)
    torch.testing.assert_close(aux, model.image_to_position(model.normalize_goal(goal)))
    # Moving the map's origin moves the located end effector and the predicted goal together, so the
    # goal-relative control input (aux - current), and the action, stay put when the state moves too.
    shift = torch.tensor([0.3, -0.2, 0.1])
    with torch.no_grad():
        model.image_to_position.bias += shift
    moved_velocity, moved_aux, moved_located = model(rgb, depth, state + shift.repeat(5), goal)
    torch.testing.assert_close(moved_aux, aux + shift)
    torch.testing.assert_close(moved_located, located + shift)
    torch.testing.assert_close(moved_velocity, velocity)
    # The localisation loss trains it, against the newest position of the state.
    loss, info = policy.forward(batch)
    loss.backward()
    _assert_finite_grads(policy)
    expected = (moved_located - batch["observation.state"][:, :3]).pow(2).sum(-1).mean()
    assert info["locate_loss"] == pytest.approx(expected.item(), rel=1e-5)


@pytest.mark.parametrize("relative", [False, True])
def test_control_without_features_sees_the_image_only_through_the_predicted_pose(relative):
    """With control_sees_features=false, two images that give the same final-pose prediction give the same
    action; with the paper's default they do not."""
    batch = _synthetic_batch(b=2)
    rgb, depth, state, goal = _model_inputs(batch)
    other_rgb = torch.rand_like(rgb)
    for sees in (False, True):
        # aux from tau alone (no features), so only the control module could look at the image
        policy = _manual_policy(
            control_relative_goal=relative,
            control_sees_features=sees,
            aux_goal_skip=True,
            output_init_std=0.5,
        )
        with torch.no_grad():
            policy.model.aux[-1].weight.zero_()
        velocity, aux, _ = policy.model(rgb, depth, state, goal)
        other_velocity, other_aux, _ = policy.model(other_rgb, depth, state, goal)
        torch.testing.assert_close(other_aux, aux)
        assert torch.allclose(other_velocity, velocity) is not sees


def test_image_goal_map_needs_tau():
    with pytest.raises(ValueError, match="use_goal=true"):
        ParamSkillConfig(image_goal_map=True, use_goal=False)


def test_image_goal_map_needs_a_pixel_tau():
    with pytest.raises(ValueError, match="pixel position"):
        _manual_policy(k=9, image_goal_map=True)


def test_aux_goal_skip_makes_aux_affine_in_tau():
    policy = _manual_policy(aux_goal_skip=True, aux_use_goal=False, output_init_std=0.5)
    batch = _synthetic_batch(b=1)
    rgb, depth, state, _ = _model_inputs(batch)
    taus = torch.tensor([[0.0, 0.0], [0.0, 1.0], [1.0, 0.0], [1.0, 1.0]])
    aux = torch.cat([policy.model(rgb, depth, state, tau[None])[1] for tau in taus])
    torch.testing.assert_close(aux[3] - aux[2], aux[1] - aux[0])  # (1,1) = (0,1) + (1,0) - (0,0)
