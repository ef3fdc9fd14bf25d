"""`lerobot-train` throughput by how its runs share the cores: LeRobot's defaults vs `CpuShare`, in one run.

    MUJOCO_GL=egl python benchmarks/bench_train_threads.py [--steps 300] [--batch-size 32]

Records a small 80x60 button2d dataset, then trains the CPU preset `--steps` steps three ways: LeRobot's
defaults (as many OpenMP threads as cores, 2 loader workers), one run with `CpuShare.of(1)`, and two
concurrent runs with `CpuShare.of(2)` each. It prints each run's final samples/s and wall time, and the
ratios to the defaults (for the pair: two runs' wall time one after the other vs together).
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")

from lerobot_paramskill.cpu_share import CpuShare  # noqa: E402
from record.recorder import RecordConfig, record  # noqa: E402

PRESET = Path(__file__).resolve().parent.parent / "configs" / "button2d_index_cpu.json"
REPO_ID = "bench/train_threads"


def train(
    root: Path, out: Path, steps: int, batch: int, env: dict[str, str], workers: int
) -> subprocess.Popen:
    cmd = [
        str(Path(sys.executable).with_name("lerobot-train")),
        f"--config_path={PRESET}",
        f"--dataset.repo_id={REPO_ID}",
        f"--dataset.root={root}",
        f"--output_dir={out}",
        f"--steps={steps}",
        f"--batch_size={batch}",
        f"--log_freq={steps}",
        f"--save_freq={steps}",
        "--env_eval_freq=0",
        f"--num_workers={workers}",
    ]
    log = (out.parent / f"{out.name}.log").open("w")
    return subprocess.Popen(cmd, env={**os.environ, **env}, stdout=log, stderr=subprocess.STDOUT)


def samples_per_s(log: Path) -> float:
    found = re.findall(r"smp/s:([0-9.]+)", log.read_text(errors="replace"))
    if not found:
        raise RuntimeError(f"no samples/s in {log}: see the log")
    return float(found[-1])


def run_together(jobs: list[tuple[str, dict, int]], root: Path, tmp: Path, args) -> tuple[float, list[float]]:
    start = time.perf_counter()
    procs = [(name, train(root, tmp / name, args.steps, args.batch_size, env, w)) for name, env, w in jobs]
    for name, proc in procs:
        if proc.wait() != 0:
            raise RuntimeError(f"lerobot-train {name} failed: see {tmp / name}.log")
    return time.perf_counter() - start, [samples_per_s(tmp / f"{name}.log") for name, _, _ in jobs]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--steps", type=int, default=300)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--episodes-per-goal", type=int, default=20)
    args = parser.parse_args()
    cpus = os.cpu_count() or 1
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        root = tmp / "dataset"
        record(
            RecordConfig(
                env="button2d",
                repo_id=REPO_ID,
                root=root,
                goals="r0c0,r0c2,r2c0",
                episodes_per_goal=args.episodes_per_goal,
                image_width=80,
                image_height=60,
                progress=False,
            )
        )
        default_env = {"OMP_NUM_THREADS": str(cpus), "MKL_NUM_THREADS": str(cpus)}
        one, two = CpuShare.of(1), CpuShare.of(2)
        t_default, (s_default,) = run_together([("default", default_env, 2)], root, tmp, args)
        t_one, (s_one,) = run_together([("share1", one.env, one.num_workers)], root, tmp, args)
        t_pair, s_pair = run_together(
            [("pair_a", two.env, two.num_workers), ("pair_b", two.env, two.num_workers)], root, tmp, args
        )
    print(f"{cpus} CPUs, lerobot-train {args.steps} steps of {args.batch_size}, CPU preset, 80x60 RGB-D")
    print(
        f"LeRobot defaults ({cpus} threads, 2 workers): {s_default:6.0f} samples/s, {t_default:5.1f} s wall"
    )
    print(
        f"CpuShare.of(1) ({one.threads} thread(s), {one.num_workers} worker(s)): {s_one:6.0f} samples/s, "
        f"{t_one:5.1f} s wall   ratio to defaults {s_one / s_default:.2f}x"
    )
    print(
        f"2 runs at once, CpuShare.of(2) each ({two.threads} thread(s), {two.num_workers} worker(s)): "
        f"{s_pair[0]:.0f} + {s_pair[1]:.0f} samples/s, {t_pair:5.1f} s wall for both   "
        f"speed-up vs one after the other {2 * t_one / t_pair:.2f}x"
    )


if __name__ == "__main__":
    main()
