"""ParamSkill policy throughput on the CPU: training samples/s and select_action latency.

Training step = forward + backward + NovoGrad step on a batch of 64 already-preprocessed 160x120 RGB-D
frames (data loading excluded), for the "cpu" vision preset and the paper-sized network, in one run;
samples/s comes from the median step time (robust to other processes briefly taking the cores).
select_action latency is measured at batch 1 (median over many calls).

    .venv/bin/python benchmarks/bench_policy.py [--threads 2] [--steps 30] [--calls 500]
"""

import argparse
import statistics
import time

import torch
from lerobot.configs.types import FeatureType, PolicyFeature

from lerobot_paramskill.configuration_paramskill import ParamSkillConfig
from lerobot_paramskill.modeling_paramskill import ParamSkillPolicy

H, W, D, K = 120, 160, 3, 2


def make_policy(preset: str, **overrides) -> ParamSkillPolicy:
    config = ParamSkillConfig(
        device="cpu",
        vision_preset=preset,
        goal_low=[0.0] * K,
        goal_high=[2.0] * K,
        input_features={
            "observation.images.rgb": PolicyFeature(FeatureType.VISUAL, (3, H, W)),
            "observation.images.depth": PolicyFeature(FeatureType.VISUAL, (1, H, W)),
            "observation.state": PolicyFeature(FeatureType.STATE, (5 * D,)),
            "observation.goal_param": PolicyFeature(FeatureType.STATE, (K,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (D,))},
        push_to_hub=False,
        **overrides,
    )
    return ParamSkillPolicy(config)


def make_batch(batch_size: int) -> dict[str, torch.Tensor]:
    g = torch.Generator().manual_seed(0)
    return {
        "observation.images.rgb": torch.rand(batch_size, 3, H, W, generator=g),
        "observation.images.depth": 500 + 500 * torch.rand(batch_size, 1, H, W, generator=g),
        "observation.state": torch.randn(batch_size, 5 * D, generator=g),
        "observation.goal_param": torch.randint(0, 3, (batch_size, K), generator=g).float(),
        "action": torch.randn(batch_size, D, generator=g),
        "final_ee_pos": torch.randn(batch_size, D, generator=g),
    }


def train_samples_per_s(policy: ParamSkillPolicy, steps: int, batch_size: int = 64) -> float:
    optimizer = policy.config.get_optimizer_preset().build(policy.get_optim_params())
    batch = make_batch(batch_size)
    policy.train()

    def step():
        loss, _ = policy.forward(batch)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        optimizer.step()

    for _ in range(3):
        step()
    # Median step time: robust to other processes briefly competing for the 2 cores.
    times = []
    for _ in range(steps):
        start = time.perf_counter()
        step()
        times.append(time.perf_counter() - start)
    return batch_size / statistics.median(times)


def select_action_ms(policy: ParamSkillPolicy, calls: int) -> float:
    batch = make_batch(1)
    policy.reset()
    for _ in range(20):
        policy.select_action(batch)
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        policy.select_action(batch)
        times.append(time.perf_counter() - start)
    return 1000 * statistics.median(times)


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--threads", type=int, default=2, help="torch intra-op threads (default 2)")
    parser.add_argument("--steps", type=int, default=30, help="timed training steps per network")
    parser.add_argument("--paper-steps", type=int, default=4, help="timed training steps, paper network")
    parser.add_argument("--calls", type=int, default=500, help="timed select_action calls")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)

    cpu = make_policy("cpu")
    paper = make_policy("paper")
    n_cpu = sum(p.numel() for p in cpu.parameters())
    n_paper = sum(p.numel() for p in paper.parameters())
    cpu_sps = train_samples_per_s(cpu, args.steps)
    paper_sps = train_samples_per_s(paper, args.paper_steps)
    cpu_ms = select_action_ms(cpu, args.calls)
    paper_ms = select_action_ms(paper, max(args.calls // 10, 20))

    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, batch 64, 160x120 RGB-D input")
    print(
        f"cpu preset   ({cpu.config.image_size[1]}x{cpu.config.image_size[0]}, {n_cpu} params): "
        f"train {cpu_sps:7.0f} samples/s   select_action (batch 1) {cpu_ms:.3f} ms"
    )
    print(
        f"paper preset ({paper.config.image_size[1]}x{paper.config.image_size[0]}, {n_paper} params): "
        f"train {paper_sps:7.0f} samples/s   select_action (batch 1) {paper_ms:.3f} ms"
    )
    print(f"speed-up cpu/paper: {cpu_sps / paper_sps:.1f}x")
    ok = cpu_sps >= 1000 and cpu_ms <= 2.0
    print(f"targets (cpu preset >= 1000 samples/s, select_action <= 2 ms): {'met' if ok else 'NOT met'}")


if __name__ == "__main__":
    main()
