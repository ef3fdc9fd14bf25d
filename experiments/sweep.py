"""`paramskill-sweep`: the paper's Fig. 5 experiment as LeRobot runs (record, lerobot-train, lerobot-eval).

For one environment, a set of tau variants and training-subset sizes k, it trains one policy per
(tau, training subset) with `lerobot-train`, evaluates it on all 9 goals with `lerobot-eval` and appends one
JSON line per run to ``<out>/results.jsonl``. Demonstrations are recorded once per goal representation, with
every goal, and each run selects its goals' episodes with ``--dataset.episodes`` (ablated tau uses the index
recording). The random subsets depend only on ``--seed`` and k, so every tau variant sees the same subsets.

Every command is printed before it runs (its output goes to a log file next to the run; ``--verbose``
shows it). Runs already in results.jsonl are skipped, so rerunning the same command resumes an interrupted
sweep; a run that fails is reported and retried on the next invocation.

Examples:
    paramskill-sweep --out outputs/sweep/button2d --env button2d --informative
    paramskill-sweep --out outputs/sweep/tiny --taus index --ks 1 --subsets-per-k 1 \\
        --episodes-per-goal 2 --steps 10 --eval-episodes 1
    paramskill-sweep --out outputs/sweep/button2d --dry-run      # print the commands, run nothing
    python -m experiments.report outputs/sweep/button2d --docs docs/results.md
"""

from __future__ import annotations

import argparse
import datetime as dt
import hashlib
import json
import math
import os
import platform
import shlex
import shutil
import subprocess
import sys
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from experiments.subsets import informative_subset, random_subsets
from lerobot_paramskill.cpu_share import CpuShare
from lerobot_paramskill.results import GoalGridResult
from sim_envs.goals import GRID_3X3, goal_name
from sim_envs.layouts import LAYOUTS

REPO_ROOT = Path(__file__).resolve().parent.parent
CONFIGS = REPO_ROOT / "configs"
ENVS = ("button2d", "button", "peg")
TAUS = ("index", "pixel", "onehot", "ablated")
# LeRobot's own policies, given index tau as `observation.environment_state` (configs/make_configs.py).
PEERS = ("act", "diffusion")
GOALS = [goal_name(g) for g in GRID_3X3]  # the 3x3 goal grid of all three environments, row-major
RESULTS_FILE = "results.jsonl"
# "subset": normalise with the training episodes' own statistics, as a recording of only those goals would
# (see experiments/views.py); "all": with the whole recording's (LeRobot's behaviour for --dataset.episodes).
STATS_MODES = ("subset", "all")
ENV_DEFAULTS = {"MUJOCO_GL": "egl", "PYOPENGL_PLATFORM": "egl", "HF_HUB_OFFLINE": "1"}


def goal_repr_of(tau: str) -> str:
    """The recording a variant trains on: ablated tau ignores the goal and the peers take index tau."""
    return "index" if tau == "ablated" or tau in PEERS else tau


def preset_path(env: str, tau: str, size: str) -> Path:
    return CONFIGS / f"{env}_{tau}_{size}.json"


def load_preset(env: str, tau: str, size: str) -> dict:
    path = preset_path(env, tau, size)
    if not path.exists():
        raise FileNotFoundError(f"no lerobot-train preset {path} (see configs/make_configs.py)")
    return json.loads(path.read_text())


def _bin(name: str) -> str:
    return str(Path(sys.executable).with_name(name))


class CommandFailed(RuntimeError):
    """A recorded/trained/evaluated subprocess exited non-zero."""


# --------------------------------------------------------------------------------------------- the plan


@dataclass(frozen=True)
class RunSpec:
    """One training run: a tau variant trained on one goal subset, evaluated on every goal."""

    env: str
    tau: str
    goals: tuple[str, ...]
    subset_index: int | None  # position among the random subsets of this k; None: informative only
    informative: bool
    seed: int
    steps: int
    episodes_per_goal: int
    eval_episodes: int
    size: str = "cpu"
    stats: str = "subset"  # normalisation statistics of the training subset ("subset") or the recording
    layout: str = "grid"  # target arrangement of the recording and the evaluation
    extra: tuple[str, ...] = ()  # extra lerobot-train / lerobot-eval arguments (they change the result)

    @property
    def k(self) -> int:
        return len(self.goals)

    @property
    def run_id(self) -> str:
        """A readable key: results.jsonl holds a run once per run_id, and its output folder is named so."""
        parts = [
            self.env,
            self.tau,
            f"k{self.k}",
            "-".join(self.goals),
            f"seed{self.seed}",
            f"steps{self.steps}",
            f"demos{self.episodes_per_goal}",
            f"eval{self.eval_episodes}",
        ]
        if self.size != "cpu":
            parts.append(self.size)
        if self.layout != "grid":
            parts.append(self.layout)
        if self.stats != "subset":
            parts.append(f"{self.stats}stats")
        if self.extra:
            parts.append("x" + hashlib.sha1("\0".join(self.extra).encode()).hexdigest()[:8])
        return "_".join(parts)


@dataclass
class SweepConfig:
    """What to sweep (the CLI's flags, one to one)."""

    out: Path
    env: str = "button2d"
    taus: Sequence[str] = TAUS
    ks: Sequence[int] = tuple(range(1, 10))
    subsets_per_k: int = 3
    informative: bool = False
    episodes_per_goal: int = 50
    steps: int | None = None  # None: the preset's
    eval_episodes: int = 10
    eval_batch_size: int = 10
    seed: int = 0
    size: str = "cpu"
    stats: str = "subset"
    layout: str = "grid"
    device: str = "cpu"
    train_args: Sequence[str] = ()
    eval_args: Sequence[str] = ()
    jobs: int = 1
    dry_run: bool = False
    verbose: bool = False
    stop_on_error: bool = False
    progress: bool = True
    command: str = ""  # the sweep command line, stored with every result

    def __post_init__(self):
        self.out = Path(self.out)
        if self.env not in ENVS:
            raise ValueError(f"env={self.env!r}: choose one of {', '.join(ENVS)}")
        unknown = [t for t in self.taus if t not in TAUS + PEERS]
        if unknown or not self.taus:
            raise ValueError(f"taus={list(self.taus)}: choose among {', '.join(TAUS + PEERS)}")
        bad_k = [k for k in self.ks if not 1 <= k <= len(GOALS)]
        if bad_k or not self.ks:
            raise ValueError(f"ks={list(self.ks)}: subset sizes must be between 1 and {len(GOALS)}")
        for name in ("episodes_per_goal", "eval_episodes", "eval_batch_size", "jobs"):
            if getattr(self, name) < 1:
                raise ValueError(f"{name}={getattr(self, name)} must be at least 1")
        if self.subsets_per_k < (0 if self.informative else 1):
            raise ValueError(
                f"subsets_per_k={self.subsets_per_k} must be at least 1 (0 only with --informative: "
                "the informative subsets alone)"
            )
        if self.layout not in LAYOUTS:
            raise ValueError(f"layout={self.layout!r}: choose one of {', '.join(LAYOUTS)}")
        if self.stats not in STATS_MODES:
            raise ValueError(f"stats={self.stats!r}: choose one of {', '.join(STATS_MODES)}")
        if self.steps is not None and self.steps < 1:
            raise ValueError(f"steps={self.steps} must be at least 1")


def plan_runs(config: SweepConfig) -> list[RunSpec]:
    """Every run of the sweep, k-major (an interrupted sweep has every tau variant at its smallest ks), then
    tau; per (k, tau) the random subsets first, then the informative one unless it was drawn already."""
    runs = []
    extra = tuple(config.train_args) + (("--",) + tuple(config.eval_args) if config.eval_args else ())
    steps = {t: config.steps or int(load_preset(config.env, t, config.size)["steps"]) for t in config.taus}
    for k in sorted(set(config.ks)):
        drawn = random_subsets(GRID_3X3, k, config.subsets_per_k, config.seed) if config.subsets_per_k else []
        subsets = [tuple(goal_name(g) for g in s) for s in drawn]
        best = tuple(goal_name(g) for g in informative_subset(k, GRID_3X3))
        entries = [(s, i, config.informative and s == best) for i, s in enumerate(subsets)]
        if config.informative and best not in subsets:
            entries.append((best, None, True))
        for tau in config.taus:
            for goals, index, informative in entries:
                runs.append(
                    RunSpec(
                        env=config.env,
                        tau=tau,
                        goals=goals,
                        subset_index=index,
                        informative=informative,
                        seed=config.seed,
                        steps=steps[tau],
                        episodes_per_goal=config.episodes_per_goal,
                        eval_episodes=config.eval_episodes,
                        size=config.size,
                        stats=config.stats,
                        layout=config.layout,
                        extra=extra,
                    )
                )
    return runs


def read_jsonl(path: Path) -> list[dict]:
    """The lines of a results file; a torn last line (a killed sweep) is skipped with a message."""
    lines = []
    if not path.exists():
        return lines
    for number, text in enumerate(path.read_text().splitlines(), 1):
        if not text.strip():
            continue
        try:
            lines.append(json.loads(text))
        except json.JSONDecodeError:
            print(f"paramskill-sweep: skipping unreadable line {number} of {path}", file=sys.stderr)
    return lines


def load_results(path: Path) -> dict[str, dict]:
    """results.jsonl as {run_id: line}."""
    return {line["run_id"]: line for line in read_jsonl(path)}


def append_result(path: Path, line: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("a") as f:
        f.write(json.dumps(line) + "\n")
        f.flush()
        os.fsync(f.fileno())


# ------------------------------------------------------------------------------------------ the commands


@dataclass(frozen=True)
class DatasetSpec:
    """The one recording of all goals that every run of a goal representation trains on."""

    env: str
    goal_repr: str
    image_width: int
    image_height: int
    seed: int
    out: Path
    layout: str = "grid"
    goal_env_state: bool = False  # tau also recorded as observation.environment_state (for the peers)

    @property
    def name(self) -> str:
        layout = "" if self.layout == "grid" else f"_{self.layout}"
        env_state = "_envstate" if self.goal_env_state else ""
        size = f"{self.image_width}x{self.image_height}"
        return f"{self.env}_{self.goal_repr}{layout}{env_state}_{size}_seed{self.seed}"

    @property
    def repo_id(self) -> str:
        return f"paramskill/sweep_{self.name}"

    @property
    def root(self) -> Path:
        return self.out / "datasets" / self.name

    @property
    def timing_file(self) -> Path:
        return self.out / "datasets" / f"{self.name}.record.json"


def record_command(ds: DatasetSpec, episodes_per_goal: int, resume: bool) -> list[str]:
    cmd = [
        _bin("paramskill-record"),
        "--env",
        ds.env,
        "--goals",
        "all",
        "--episodes-per-goal",
        str(episodes_per_goal),
        "--goal-repr",
        ds.goal_repr,
        "--repo-id",
        ds.repo_id,
        "--root",
        str(ds.root),
        "--image-width",
        str(ds.image_width),
        "--image-height",
        str(ds.image_height),
        "--seed",
        str(ds.seed),
        "--layout",
        ds.layout,
    ]
    if ds.goal_env_state:
        cmd.append("--goal-env-state")
    return cmd + (["--resume"] if resume else [])


def train_command(
    spec: RunSpec,
    ds: DatasetSpec,
    episodes: Sequence[int],
    output_dir: Path,
    config: SweepConfig,
    root: Path | None = None,
) -> list[str]:
    """``root``: the dataset folder to train from (a subset-statistics view of ``ds``; default: ds.root)."""
    return [
        _bin("lerobot-train"),
        f"--config_path={preset_path(spec.env, spec.tau, spec.size)}",
        f"--dataset.repo_id={ds.repo_id}",
        f"--dataset.root={root or ds.root}",
        "--dataset.episodes=[" + ",".join(str(e) for e in episodes) + "]",
        f"--output_dir={output_dir}",
        f"--steps={spec.steps}",
        f"--seed={spec.seed}",
        "--env_eval_freq=0",
        "--policy.push_to_hub=false",
        f"--policy.device={config.device}",
        f"--num_workers={CpuShare.of(config.jobs).num_workers}",
        *config.train_args,
    ]


def eval_command(spec: RunSpec, ds: DatasetSpec, model: Path, output_dir: Path, config: SweepConfig) -> list:
    return [
        _bin("lerobot-eval"),
        f"--policy.path={model}",
        f"--env.type=paramskill_{spec.env}",
        f"--env.image_width={ds.image_width}",
        f"--env.image_height={ds.image_height}",
        f"--env.goal_repr={ds.goal_repr}",
        f"--env.layout={ds.layout}",
        "--env.goals=all",
        f"--eval.n_episodes={spec.eval_episodes}",
        f"--eval.batch_size={min(config.eval_batch_size, spec.eval_episodes)}",
        "--eval.use_async_envs=false",
        f"--output_dir={output_dir}",
        f"--policy.device={config.device}",
        *config.eval_args,
    ]


def predicted_episodes(goals: Sequence[str], episodes_per_goal: int) -> list[int]:
    """The episode indices a fresh recording of all goals will give ``goals`` (it goes round-robin)."""
    index = {name: i for i, name in enumerate(GOALS)}
    return sorted(j * len(GOALS) + index[g] for g in goals for j in range(episodes_per_goal))


def run_logged(cmd: list[str], log: Path | None, verbose: bool, env: dict[str, str] | None = None) -> float:
    """Print ``cmd``, run it (output to ``log`` unless verbose) and return its wall time in seconds.

    ``env``: defaults for environment variables the caller's environment does not set.
    """
    tqdm.write(f"$ {shlex.join(cmd)}")
    env = {**ENV_DEFAULTS, **(env or {}), **os.environ}
    start = time.monotonic()
    if verbose or log is None:
        code = subprocess.run(cmd, env=env).returncode
    else:
        log.parent.mkdir(parents=True, exist_ok=True)
        with log.open("w") as f:
            code = subprocess.run(cmd, env=env, stdout=f, stderr=subprocess.STDOUT).returncode
    seconds = time.monotonic() - start
    if code != 0:
        tail = ""
        if log is not None and log.exists() and not verbose:
            tail = "\n" + "\n".join(log.read_text(errors="replace").splitlines()[-30:])
        raise CommandFailed(f"{Path(cmd[0]).name} exited with {code} (log: {log}){tail}")
    return seconds


Runner = Callable[[list[str], Path | None, bool, dict[str, str] | None], float]


# ------------------------------------------------------------------------------------------- the sweep


@dataclass
class SweepOutcome:
    planned: int = 0
    skipped: int = 0
    completed: list[dict] = field(default_factory=list)
    failed: list[tuple[str, str]] = field(default_factory=list)
    interrupted: bool = False

    @property
    def exit_code(self) -> int:
        return 130 if self.interrupted else (1 if self.failed else 0)


class Sweep:
    """Plans, resumes and runs a sweep. ``runner`` runs one command (swap it in tests)."""

    def __init__(self, config: SweepConfig, runner: Runner = run_logged):
        self.config = config
        self.runner = runner
        self.results_path = config.out / RESULTS_FILE
        self.cpu_env = CpuShare.of(config.jobs).env
        self._episodes: dict[str, dict[str, list[int]]] = {}

    # --- datasets
    def dataset(self, tau: str) -> DatasetSpec:
        env_cfg = load_preset(self.config.env, tau, self.config.size)["env"]
        return DatasetSpec(
            env=self.config.env,
            goal_repr=goal_repr_of(tau),
            image_width=int(env_cfg["image_width"]),
            image_height=int(env_cfg["image_height"]),
            seed=self.config.seed,
            out=self.config.out,
            layout=self.config.layout,
            goal_env_state=tau in PEERS,
        )

    def recorded_episodes(self, ds: DatasetSpec) -> dict[str, list[int]]:
        """{goal name: episode indices} of a recording, empty when it does not exist (yet)."""
        if not ds.root.exists():
            return {}
        from record.goal_episodes import episodes_by_goal, load_metadata

        try:
            return episodes_by_goal(load_metadata(ds.repo_id, ds.root))
        except Exception:  # noqa: BLE001 - a recording killed before its first commit: resume repairs it
            return {}

    def ensure_dataset(self, ds: DatasetSpec) -> dict:
        """Record (or extend) ``ds`` to the sweep's episodes per goal; returns its timing record."""
        need = self.config.episodes_per_goal
        have = self.recorded_episodes(ds)
        timing = json.loads(ds.timing_file.read_text()) if ds.timing_file.exists() else {}
        if all(len(have.get(g, [])) >= need for g in GOALS):
            self._episodes[ds.name] = have
            return timing
        cmd = record_command(ds, need, resume=ds.root.exists())
        tqdm.write(f"\n=== record {ds.goal_repr} demonstrations of all {len(GOALS)} goals ({need} each) ===")
        seconds = self.runner(cmd, ds.root.parent / f"{ds.name}.record.log", self.config.verbose, None)
        timing = {
            "seconds": timing.get("seconds", 0.0) + seconds,
            "commands": [*timing.get("commands", []), shlex.join(cmd)],
            "episodes_per_goal": need,
        }
        ds.timing_file.parent.mkdir(parents=True, exist_ok=True)
        ds.timing_file.write_text(json.dumps(timing, indent=2) + "\n")
        self._episodes[ds.name] = self.recorded_episodes(ds)
        return timing

    def episodes_for(self, spec: RunSpec, ds: DatasetSpec) -> list[int]:
        """The first ``episodes_per_goal`` episodes of each training goal, sorted."""
        grouped = self._episodes.get(ds.name)
        if grouped is None:
            grouped = self._episodes[ds.name] = self.recorded_episodes(ds)
        missing = [g for g in spec.goals if len(grouped.get(g, [])) < spec.episodes_per_goal]
        if missing:
            raise CommandFailed(f"{ds.root} holds fewer than {spec.episodes_per_goal} episodes of {missing}")
        return sorted(e for g in spec.goals for e in grouped[g][: spec.episodes_per_goal])

    # --- runs
    def run_dir(self, spec: RunSpec) -> Path:
        return self.config.out / "runs" / spec.run_id

    def view_dir(self, spec: RunSpec) -> Path:
        return self.run_dir(spec) / "dataset"

    def make_view(self, ds: DatasetSpec, episodes: Sequence[int], view: Path) -> None:
        """The recording with the training episodes' own normalisation statistics (experiments/views.py)."""
        from experiments.views import make_view, subset_stats

        tqdm.write(f"(dataset view with the statistics of the {len(episodes)} training episodes: {view})")
        make_view(ds.root, view, subset_stats(ds.repo_id, ds.root, episodes))

    def run_one(self, spec: RunSpec, ds: DatasetSpec, record_timing: dict) -> dict:
        """Train and evaluate one run; returns its results.jsonl line."""
        started = _now()
        run_dir = self.run_dir(spec)
        train_dir, eval_dir = run_dir / "train", run_dir / "eval"
        model = train_dir / "checkpoints" / "last" / "pretrained_model"
        episodes = self.episodes_for(spec, ds)
        view = self.view_dir(spec) if spec.stats == "subset" else None
        train_cmd = train_command(spec, ds, episodes, train_dir, self.config, view)
        train_time_file = run_dir / "train_time.json"
        if (model / "model.safetensors").exists() and train_time_file.exists():
            train_s = json.loads(train_time_file.read_text())["seconds"]  # trained, then the eval failed
            tqdm.write(f"(trained before: {model})")
        else:
            if train_dir.exists():  # an interrupted training run: lerobot-train refuses an existing dir
                shutil.rmtree(train_dir)
            if view is not None:
                self.make_view(ds, episodes, view)
            train_s = self.runner(train_cmd, run_dir / "train.log", self.config.verbose, self.cpu_env)
            train_time_file.write_text(json.dumps({"seconds": train_s}) + "\n")
        if eval_dir.exists():
            shutil.rmtree(eval_dir)
        eval_cmd = eval_command(spec, ds, model, eval_dir, self.config)
        eval_s = self.runner(eval_cmd, run_dir / "eval.log", self.config.verbose, self.cpu_env)
        eval_info = json.loads((eval_dir / "eval_info.json").read_text())
        result = GoalGridResult.from_eval_info(eval_info, list(spec.goals))
        missing = sorted(set(GOALS) - set(result.success))
        if missing:
            raise CommandFailed(f"lerobot-eval reported no result for goals {missing}")
        return {
            "run_id": spec.run_id,
            "env": spec.env,
            "tau": spec.tau,
            "goal_repr": ds.goal_repr,
            "k": spec.k,
            "subset": list(spec.goals),
            "subset_index": spec.subset_index,
            "informative": spec.informative,
            "seed": spec.seed,
            "steps": spec.steps,
            "episodes_per_goal": spec.episodes_per_goal,
            "train_episodes": len(episodes),
            "eval_episodes": spec.eval_episodes,
            "size": spec.size,
            "stats": spec.stats,
            "layout": spec.layout,
            "success": result.success,
            "eval_n_episodes": result.episodes,
            **{name: None if math.isnan(v) else v for name, v in result.summary().items()},
            "record_s": record_timing.get("seconds"),
            "train_s": train_s,
            "eval_s": eval_s,
            "started_at": started,
            "finished_at": _now(),
            "preset": str(preset_path(spec.env, spec.tau, spec.size).relative_to(REPO_ROOT)),
            "preset_config": load_preset(spec.env, spec.tau, spec.size),
            "train_args": list(self.config.train_args),
            "eval_args": list(self.config.eval_args),
            "commands": {
                "record": record_timing.get("commands", []),
                "train": shlex.join(train_cmd),
                "eval": shlex.join(eval_cmd),
            },
            "sweep_command": self.config.command,
            "dataset": {"repo_id": ds.repo_id, "root": str(ds.root), "view": str(view) if view else None},
            "train_config": str(model / "train_config.json"),
            "eval_info": str(eval_dir / "eval_info.json"),
            "host": {"cpus": os.cpu_count(), "platform": platform.platform(), "jobs": self.config.jobs},
            "versions": _versions(),
        }

    def _run_announced(self, spec: RunSpec, ds: DatasetSpec, record_timing: dict) -> dict:
        tqdm.write(f"\n=== {spec.run_id} ===")
        return self.run_one(spec, ds, record_timing)

    def run(self) -> SweepOutcome:
        plan = plan_runs(self.config)
        done = load_results(self.results_path)
        presets = {key: load_preset(*key) for key in {(s.env, s.tau, s.size) for s in plan}}
        pending = []
        for spec in plan:
            if spec.run_id in done:
                if done[spec.run_id].get("preset_config") == presets[spec.env, spec.tau, spec.size]:
                    continue
                # the preset changed since: train again, from scratch (the last line wins)
                tqdm.write(
                    f"{spec.run_id}: results.jsonl holds it from another version of its preset; rerunning"
                )
                shutil.rmtree(self.run_dir(spec), ignore_errors=True)
            pending.append(spec)
        outcome = SweepOutcome(planned=len(plan), skipped=len(plan) - len(pending))
        print(
            f"sweep {self.config.env}: {len(plan)} runs planned, {outcome.skipped} already in "
            f"{self.results_path}, {len(pending)} to run",
            flush=True,
        )
        datasets = {}
        for spec in pending:
            ds = self.dataset(spec.tau)
            datasets.setdefault(ds.name, ds)
        if self.config.dry_run:
            self._print_dry_run(pending, datasets)
            return outcome
        timings = {}
        try:
            for name, ds in datasets.items():
                timings[name] = self.ensure_dataset(ds)
        except KeyboardInterrupt:
            outcome.interrupted = True
            print("interrupted while recording: rerun the same command to resume", file=sys.stderr)
            return outcome
        except CommandFailed as err:
            outcome.failed.append(("record", str(err)))
            print(f"paramskill-sweep: recording failed: {err}", file=sys.stderr)
            return outcome

        bar = tqdm(total=len(plan), initial=outcome.skipped, unit="run", disable=not self.config.progress)
        # Runs are subprocesses, so threads suffice to keep `jobs` of them going; results are written here,
        # in the order they finish, so an interrupted sweep keeps every finished run.
        pool = ThreadPoolExecutor(max_workers=self.config.jobs)
        futures = {}
        try:
            for spec in pending:
                ds = self.dataset(spec.tau)
                futures[pool.submit(self._run_announced, spec, ds, timings[ds.name])] = spec
            for future in as_completed(futures):
                spec = futures[future]
                bar.update(1)
                try:
                    line = future.result()
                except Exception as err:  # noqa: BLE001 - one broken run must not end a sweep of hours
                    outcome.failed.append((spec.run_id, f"{type(err).__name__}: {err}"))
                    tqdm.write(f"FAILED {spec.run_id}: {type(err).__name__}: {err}")
                    if self.config.stop_on_error:
                        break
                    continue
                append_result(self.results_path, line)
                outcome.completed.append(line)
                unseen = "-" if line["unseen"] is None else f"{line['unseen']:.0f}%"
                bar.set_description(f"{spec.tau} k={spec.k}")
                bar.set_postfix_str(
                    f"last: {spec.tau} k={spec.k} all {line['overall']:.0f}% unseen {unseen} "
                    f"({line['train_s'] + line['eval_s']:.0f} s)"
                )
        except KeyboardInterrupt:
            outcome.interrupted = True
        finally:
            pool.shutdown(wait=True, cancel_futures=True)
            bar.close()
        print(
            f"done: {len(outcome.completed)} runs added to {self.results_path}, {outcome.skipped} skipped, "
            f"{len(outcome.failed)} failed"
            + (" (interrupted: rerun the same command to resume)" if outcome.interrupted else ""),
            flush=True,
        )
        for run_id, err in outcome.failed:
            print(f"  failed: {run_id}: {err.splitlines()[0]}", file=sys.stderr)
        return outcome

    def _print_dry_run(self, pending: list[RunSpec], datasets: dict[str, DatasetSpec]) -> None:
        print("dry run: the commands the sweep would run")
        for ds in datasets.values():
            have = self.recorded_episodes(ds)
            if all(len(have.get(g, [])) >= self.config.episodes_per_goal for g in GOALS):
                print(f"# dataset {ds.root} is complete")
            else:
                print(shlex.join(record_command(ds, self.config.episodes_per_goal, ds.root.exists())))
        for spec in pending:
            ds = datasets[self.dataset(spec.tau).name]
            have = self.recorded_episodes(ds)
            if all(len(have.get(g, [])) >= spec.episodes_per_goal for g in spec.goals):
                episodes = sorted(e for g in spec.goals for e in have[g][: spec.episodes_per_goal])
            else:
                episodes = predicted_episodes(spec.goals, spec.episodes_per_goal)
            train_dir = self.run_dir(spec) / "train"
            model = train_dir / "checkpoints" / "last" / "pretrained_model"
            print(f"# {spec.run_id}")
            view = self.view_dir(spec) if spec.stats == "subset" else None
            print(shlex.join(train_command(spec, ds, episodes, train_dir, self.config, view)))
            print(shlex.join(eval_command(spec, ds, model, self.run_dir(spec) / "eval", self.config)))


def _now() -> str:
    return dt.datetime.now(dt.UTC).isoformat(timespec="seconds")


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    versions = {}
    for dist in ("lerobot", "torch", "mujoco", "lerobot_policy_paramskill"):
        try:
            versions[dist] = version(dist)
        except PackageNotFoundError:
            pass
    try:
        versions["git_commit"] = subprocess.run(
            ["git", "-C", str(REPO_ROOT), "rev-parse", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return versions


# ---------------------------------------------------------------------------------------------- the CLI


def parse_ks(text: str) -> list[int]:
    """ "1-9", "1,3,5" or "1-3,9" -> sorted subset sizes."""
    ks: set[int] = set()
    for part in text.split(","):
        part = part.strip()
        if "-" in part:
            low, high = part.split("-", 1)
            ks.update(range(int(low), int(high) + 1))
        elif part:
            ks.add(int(part))
    return sorted(ks)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="paramskill-sweep", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--out", type=Path, help="sweep folder (default: outputs/sweep/<env>)")
    parser.add_argument("--env", default="button2d", choices=ENVS)
    parser.add_argument(
        "--taus",
        default=",".join(TAUS),
        help=f"comma-separated tau variants (default: {','.join(TAUS)}) and LeRobot peers "
        f"({','.join(PEERS)}: index tau as observation.environment_state)",
    )
    parser.add_argument("--ks", default="1-9", help='training-subset sizes: "1-9" (default), "1,3,9", ...')
    parser.add_argument(
        "--subsets-per-k",
        type=int,
        default=3,
        help="random subsets per k (default 3; 0 with --informative: the informative subsets only)",
    )
    parser.add_argument(
        "--informative", action="store_true", help="also train the informative subset of each k"
    )
    parser.add_argument("--episodes-per-goal", type=int, default=50, help="demos per goal (default 50)")
    parser.add_argument("--steps", type=int, help="lerobot-train steps (default: the preset's)")
    parser.add_argument("--eval-episodes", type=int, default=10, help="eval episodes per goal (default 10)")
    parser.add_argument("--eval-batch-size", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="seeds the subsets, the recording and training")
    parser.add_argument("--size", default="cpu", choices=["cpu", "paper"], help="preset size (default cpu)")
    parser.add_argument(
        "--stats",
        default="subset",
        choices=STATS_MODES,
        help="normalise with the training subset's statistics (default) or the whole recording's",
    )
    parser.add_argument(
        "--layout",
        default="grid",
        choices=LAYOUTS,
        help="target arrangement to record and evaluate (default grid; shift: the grid placed at random "
        "every episode, so the policy must find it in the image)",
    )
    parser.add_argument("--device", default="cpu", help="--policy.device for training and evaluation")
    parser.add_argument(
        "--train-arg", action="append", default=[], metavar="ARG", help="extra lerobot-train arg (repeatable)"
    )
    parser.add_argument(
        "--eval-arg", action="append", default=[], metavar="ARG", help="extra lerobot-eval arg (repeatable)"
    )
    parser.add_argument(
        "--jobs",
        type=int,
        default=1,
        help="runs trained and evaluated at once, each on its share of the cores (default 1; on 2 cores, "
        "2 finish a sweep ~1.5x sooner)",
    )
    parser.add_argument("--dry-run", action="store_true", help="print the commands, run nothing")
    parser.add_argument("--verbose", action="store_true", help="show LeRobot's output instead of logging it")
    parser.add_argument("--stop-on-error", action="store_true", help="stop at the first failed run")
    return parser


def config_from_args(args: argparse.Namespace, command: str = "") -> SweepConfig:
    return SweepConfig(
        out=args.out if args.out is not None else Path("outputs/sweep") / args.env,
        env=args.env,
        taus=[t.strip() for t in args.taus.split(",") if t.strip()],
        ks=parse_ks(args.ks),
        subsets_per_k=args.subsets_per_k,
        informative=args.informative,
        episodes_per_goal=args.episodes_per_goal,
        steps=args.steps,
        eval_episodes=args.eval_episodes,
        eval_batch_size=args.eval_batch_size,
        seed=args.seed,
        size=args.size,
        stats=args.stats,
        layout=args.layout,
        device=args.device,
        train_args=args.train_arg,
        eval_args=args.eval_arg,
        jobs=args.jobs,
        dry_run=args.dry_run,
        verbose=args.verbose,
        stop_on_error=args.stop_on_error,
        command=command,
    )


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    args = build_parser().parse_args(argv)
    try:
        config = config_from_args(args, shlex.join(["paramskill-sweep", *argv]))
        return Sweep(config).run().exit_code
    except (ValueError, FileNotFoundError) as err:
        print(f"paramskill-sweep: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
