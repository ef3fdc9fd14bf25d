"""The sweep runner without LeRobot: its plan, its commands, resuming, failures and the dry run."""

from __future__ import annotations

import json
import shlex
from pathlib import Path

import pytest

from experiments import sweep as sweep_mod
from experiments.subsets import informative_subset
from experiments.sweep import (
    GOALS,
    CommandFailed,
    Sweep,
    SweepConfig,
    load_results,
    parse_ks,
    plan_runs,
    predicted_episodes,
)
from lerobot_paramskill.cpu_share import CpuShare
from sim_envs.goals import goal_name


def _arg(cmd: list[str], flag: str) -> str:
    values = [a.split("=", 1)[1] for a in cmd if a.startswith(flag + "=")]
    assert len(values) == 1, f"{flag} in {cmd}"
    return values[0]


class FakeLeRobot:
    """Stands in for paramskill-record / lerobot-train / lerobot-eval: writes what they would write.

    Evaluation gives 100% on the training goals and 0% elsewhere; ``fail`` names run ids whose eval fails.
    """

    def __init__(self):
        self.calls: list[list[str]] = []
        self.envs: list[dict | None] = []
        self.recorded: dict[str, int] = {}
        self.fail: set[str] = set()

    def __call__(self, cmd: list[str], log: Path | None, verbose: bool, env: dict | None) -> float:
        self.calls.append(cmd)
        self.envs.append(env)
        name = Path(cmd[0]).name
        if name == "paramskill-record":
            root = Path(cmd[cmd.index("--root") + 1])
            root.mkdir(parents=True, exist_ok=True)
            self.recorded[root.name] = int(cmd[cmd.index("--episodes-per-goal") + 1])
        elif name == "lerobot-train":
            model = Path(_arg(cmd, "--output_dir")) / "checkpoints" / "last" / "pretrained_model"
            model.mkdir(parents=True)
            episodes = json.loads(_arg(cmd, "--dataset.episodes"))
            (model / "model.safetensors").write_text(json.dumps(episodes))
        elif name == "lerobot-eval":
            out = Path(_arg(cmd, "--output_dir"))
            run_id = out.parent.name
            if run_id in self.fail:
                raise CommandFailed(f"lerobot-eval exited with 1 ({run_id})")
            model = Path(_arg(cmd, "--policy.path"))
            seen = {GOALS[e % len(GOALS)] for e in json.loads((model / "model.safetensors").read_text())}
            n = int(_arg(cmd, "--eval.n_episodes"))
            groups = {g: {"pc_success": 100.0 if g in seen else 0.0, "n_episodes": n} for g in GOALS}
            out.mkdir(parents=True)
            (out / "eval_info.json").write_text(json.dumps({"per_group": groups, "overall": {}}))
        else:
            raise AssertionError(f"unexpected command {cmd}")
        return 1.5

    def names(self) -> list[str]:
        return [Path(c[0]).name for c in self.calls]


class FakeSweep(Sweep):
    """A sweep whose recordings are FakeLeRobot's (round-robin episode layout, as paramskill-record's)."""

    def recorded_episodes(self, ds):
        count = self.runner.recorded.get(ds.name, 0)
        return {g: [i + len(GOALS) * j for j in range(count)] for i, g in enumerate(GOALS)} if count else {}

    def make_view(self, ds, episodes, view):  # tested against a real recording in test_views.py
        view.mkdir(parents=True, exist_ok=True)
        (view / "episodes.json").write_text(json.dumps(list(episodes)))


def _config(tmp_path: Path, **kw) -> SweepConfig:
    base = dict(
        out=tmp_path / "sweep",
        taus=["index"],
        ks=[1, 3],
        subsets_per_k=2,
        episodes_per_goal=2,
        steps=10,
        eval_episodes=1,
        progress=False,
    )
    return SweepConfig(**{**base, **kw})


def test_the_full_2d_figure_is_100_runs_with_the_same_subsets_for_every_tau(tmp_path):
    runs = plan_runs(SweepConfig(out=tmp_path))
    assert len(runs) == 4 * (8 * 3 + 1)
    assert len({r.run_id for r in runs}) == len(runs)
    by_tau = {tau: [r.goals for r in runs if r.tau == tau] for tau in ("index", "pixel", "onehot", "ablated")}
    assert by_tau["index"] == by_tau["pixel"] == by_tau["onehot"] == by_tau["ablated"]
    assert [r.goals for r in runs if r.k == 9 and r.tau == "index"] == [tuple(GOALS)]
    assert {r.steps for r in runs} == {1000}  # the preset's when --steps is not given


def test_informative_subsets_are_added_once_and_marked(tmp_path):
    runs = plan_runs(_config(tmp_path, ks=range(1, 10), subsets_per_k=3, informative=True))
    plain = plan_runs(_config(tmp_path, ks=range(1, 10), subsets_per_k=3))
    informative = [r for r in runs if r.informative]
    assert [r.k for r in informative] == list(range(1, 10))
    for r in informative:
        assert r.goals == tuple(goal_name(g) for g in informative_subset(r.k))
    assert len(runs) == len(plain) + sum(r.subset_index is None for r in informative)
    assert [r for r in informative if r.k == 9][0].subset_index == 0  # k=9: the one random subset itself


def test_informative_subsets_alone(tmp_path):
    runs = plan_runs(_config(tmp_path, ks=[3, 9], subsets_per_k=0, informative=True))
    assert [r.goals for r in runs] == [("r0c0", "r0c2", "r2c0"), tuple(GOALS)]
    assert all(r.informative and r.subset_index is None for r in runs)
    with pytest.raises(ValueError, match="0 only with --informative"):
        _config(tmp_path, subsets_per_k=0)


def test_commands(tmp_path):
    config = _config(tmp_path, taus=["ablated"], train_args=["--batch_size=32"], device="cpu")
    spec = plan_runs(config)[0]
    sweep = Sweep(config)
    ds = sweep.dataset(spec.tau)
    assert ds.goal_repr == "index" and (ds.image_width, ds.image_height) == (80, 60)
    train = sweep_mod.train_command(spec, ds, [0, 9], tmp_path / "t", config)
    assert Path(train[0]).name == "lerobot-train"
    assert _arg(train, "--config_path").endswith("configs/button2d_ablated_cpu.json")
    assert _arg(train, "--dataset.episodes") == "[0,9]"
    assert _arg(train, "--dataset.root") == str(ds.root)
    view = sweep_mod.train_command(spec, ds, [0, 9], tmp_path / "t", config, root=tmp_path / "view")
    assert _arg(view, "--dataset.root") == str(tmp_path / "view")
    assert _arg(train, "--steps") == "10" and _arg(train, "--env_eval_freq") == "0"
    assert _arg(train, "--policy.push_to_hub") == "false" and train[-1] == "--batch_size=32"
    evaluation = sweep_mod.eval_command(spec, ds, tmp_path / "m", tmp_path / "e", config)
    assert _arg(evaluation, "--env.type") == "paramskill_button2d"
    assert _arg(evaluation, "--env.goal_repr") == "index"
    assert _arg(evaluation, "--eval.n_episodes") == "1" and _arg(evaluation, "--eval.batch_size") == "1"
    assert _arg(evaluation, "--eval.use_async_envs") == "false"
    record = sweep_mod.record_command(ds, 50, resume=True)
    assert record[record.index("--goals") + 1] == "all" and record[-1] == "--resume"
    assert record[record.index("--image-width") + 1] == "80"
    # extra training arguments and the stats mode change the run id: such runs are kept apart
    plain = plan_runs(_config(tmp_path, taus=["ablated"]))[0]
    assert spec.run_id != plain.run_id
    assert plan_runs(_config(tmp_path, taus=["ablated"], stats="all"))[0].run_id == plain.run_id + "_allstats"


def test_peers_train_on_an_index_recording_with_tau_as_environment_state(tmp_path):
    config = _config(tmp_path, taus=["index", "act", "diffusion"])
    sweep = Sweep(config)
    index, act, diffusion = (sweep.dataset(t) for t in ("index", "act", "diffusion"))
    assert act == diffusion and act.goal_repr == "index" and act.goal_env_state
    assert act.name != index.name and not index.goal_env_state
    assert "--goal-env-state" in sweep_mod.record_command(act, 50, resume=False)
    assert "--goal-env-state" not in sweep_mod.record_command(index, 50, resume=False)
    spec = next(s for s in plan_runs(config) if s.tau == "act")
    train = sweep_mod.train_command(spec, act, [0], tmp_path / "t", config)
    assert _arg(train, "--config_path").endswith("configs/button2d_act_cpu.json")
    assert {r.steps for r in plan_runs(config)} == {10}


def test_predicted_episodes_follow_the_round_robin_recording():
    assert predicted_episodes(["r0c0", "r2c2"], 2) == [0, 8, 9, 17]


def test_sweep_runs_then_resumes_without_rerunning(tmp_path):
    fake = FakeLeRobot()
    outcome = FakeSweep(_config(tmp_path, command="paramskill-sweep --test"), runner=fake).run()
    assert outcome.exit_code == 0 and len(outcome.completed) == 4 and outcome.skipped == 0
    assert fake.names() == ["paramskill-record"] + ["lerobot-train", "lerobot-eval"] * 4
    results = load_results(tmp_path / "sweep" / "results.jsonl")
    assert len(results) == 4
    line = next(iter(results.values()))
    assert line["k"] == 1 and line["overall"] == pytest.approx(100 / 9) and line["unseen"] == 0.0
    assert line["seen"] == 100.0 and line["train_episodes"] == 2
    assert line["sweep_command"] == "paramskill-sweep --test"
    assert set(line["success"]) == set(GOALS) and line["record_s"] == 1.5
    train = shlex.split(line["commands"]["train"])
    assert train[0].endswith("lerobot-train") and line["stats"] == "subset"
    view = Path(_arg(train, "--dataset.root"))  # the training subset's own statistics
    assert view == tmp_path / "sweep" / "runs" / line["run_id"] / "dataset"
    assert json.loads((view / "episodes.json").read_text()) == json.loads(_arg(train, "--dataset.episodes"))

    again = FakeLeRobot()
    again.recorded = fake.recorded
    outcome = FakeSweep(_config(tmp_path), runner=again).run()
    assert outcome.skipped == 4 and not outcome.completed and again.calls == []

    # a bigger sweep runs only what is new
    outcome = FakeSweep(_config(tmp_path, ks=[1, 3, 9]), runner=again).run()
    assert outcome.skipped == 4 and len(outcome.completed) == 1 and outcome.completed[0]["k"] == 9
    assert again.names() == ["lerobot-train", "lerobot-eval"]


def test_a_run_whose_preset_changed_since_is_trained_again(tmp_path, monkeypatch):
    fake = FakeLeRobot()
    FakeSweep(_config(tmp_path, ks=[1], subsets_per_k=1), runner=fake).run()
    (run_id,) = load_results(tmp_path / "sweep" / "results.jsonl")
    trained = tmp_path / "sweep" / "runs" / run_id / "train_time.json"
    assert trained.exists()

    original = sweep_mod.load_preset
    monkeypatch.setattr(sweep_mod, "load_preset", lambda *a: {**original(*a), "steps": 1234})
    again = FakeLeRobot()
    again.recorded = fake.recorded
    outcome = FakeSweep(_config(tmp_path, ks=[1], subsets_per_k=1), runner=again).run()
    assert len(outcome.completed) == 1 and again.names() == ["lerobot-train", "lerobot-eval"]
    (line,) = load_results(tmp_path / "sweep" / "results.jsonl").values()  # the last line wins
    assert line["preset_config"]["steps"] == 1234


@pytest.mark.parametrize(
    ("jobs", "cpus", "threads", "workers"),
    [(1, 2, 1, 1), (2, 2, 1, 0), (3, 2, 1, 0), (1, 8, 6, 2), (2, 8, 3, 1)],
)
def test_cpu_share_never_oversubscribes_the_cores(jobs, cpus, threads, workers):
    share = CpuShare.of(jobs, cpus)
    assert (share.threads, share.num_workers) == (threads, workers)
    assert share.env["OMP_NUM_THREADS"] == str(threads)


def test_parallel_jobs_give_the_same_results_as_one_at_a_time(tmp_path):
    serial, parallel = FakeLeRobot(), FakeLeRobot()
    FakeSweep(_config(tmp_path / "a"), runner=serial).run()
    outcome = FakeSweep(_config(tmp_path / "b", jobs=2), runner=parallel).run()
    assert outcome.exit_code == 0 and len(outcome.completed) == 4

    def by_run(out):
        return {k: v["success"] for k, v in load_results(out / "results.jsonl").items()}

    assert by_run(tmp_path / "a" / "sweep") == by_run(tmp_path / "b" / "sweep")
    trains = [c for c in parallel.calls if Path(c[0]).name == "lerobot-train"]
    share = CpuShare.of(2)
    assert {_arg(c, "--num_workers") for c in trains} == {str(share.num_workers)}
    assert all(
        env == share.env for c, env in zip(parallel.calls, parallel.envs, strict=True) if "lerobot" in c[0]
    )


def test_a_failed_eval_is_reported_retried_and_does_not_retrain(tmp_path):
    fake = FakeLeRobot()
    config = _config(tmp_path)
    target = plan_runs(config)[1].run_id
    fake.fail = {target}
    outcome = FakeSweep(config, runner=fake).run()
    assert outcome.exit_code == 1 and [f[0] for f in outcome.failed] == [target]
    assert target not in load_results(config.out / "results.jsonl") and len(outcome.completed) == 3

    fake.fail, fake.calls = set(), []
    outcome = FakeSweep(config, runner=fake).run()
    assert outcome.exit_code == 0 and [line["run_id"] for line in outcome.completed] == [target]
    assert fake.names() == ["lerobot-eval"]  # the checkpoint of the failed run is reused
    assert outcome.completed[0]["train_s"] == 1.5


def test_an_interrupted_training_run_is_started_over(tmp_path):
    fake = FakeLeRobot()
    config = _config(tmp_path, ks=[1], subsets_per_k=1)
    spec = plan_runs(config)[0]
    stale = config.out / "runs" / spec.run_id / "train" / "checkpoints"
    stale.mkdir(parents=True)  # lerobot-train refuses an existing output dir: the sweep must clear it
    fake.recorded = {}
    outcome = FakeSweep(config, runner=fake).run()
    assert outcome.exit_code == 0 and fake.names() == ["paramskill-record", "lerobot-train", "lerobot-eval"]


def test_a_torn_results_line_is_ignored(tmp_path, make_line):
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(make_line("index", ["r0c0"])) + "\n" + '{"run_id": "tor')
    assert len(load_results(path)) == 1


def test_dry_run_prints_the_commands_and_runs_nothing(tmp_path, capsys):
    def refuse(cmd, log, verbose, env):
        raise AssertionError(f"dry run ran {cmd}")

    config = _config(tmp_path, taus=["index", "ablated", "pixel"], ks=[2], subsets_per_k=1, dry_run=True)
    outcome = Sweep(config, runner=refuse).run()
    out = capsys.readouterr().out
    assert outcome.exit_code == 0 and not (config.out / "results.jsonl").exists()
    lines = out.splitlines()
    records = [ln for ln in lines if "paramskill-record" in ln]
    assert len(records) == 2  # index (shared with ablated) and pixel
    assert sum("lerobot-train" in ln for ln in lines) == 3 and sum("lerobot-eval" in ln for ln in lines) == 3
    train = shlex.split(next(ln for ln in lines if "lerobot-train" in ln))
    goals = plan_runs(config)[0].goals
    assert json.loads(_arg(train, "--dataset.episodes")) == predicted_episodes(goals, 2)


def test_cli_dry_run_and_errors(tmp_path, capsys):
    code = sweep_mod.main(["--out", str(tmp_path / "s"), "--taus", "onehot", "--ks", "1-2", "--dry-run"])
    assert code == 0
    out = capsys.readouterr().out
    assert "6 runs planned" in out and "--env.goal_repr=onehot" in out
    assert sweep_mod.main(["--out", str(tmp_path / "s"), "--taus", "nope"]) == 2
    assert sweep_mod.main(["--out", str(tmp_path / "s"), "--ks", "0-3"]) == 2


def test_parse_ks():
    assert parse_ks("1-9") == list(range(1, 10))
    assert parse_ks("1,3, 9") == [1, 3, 9]
    assert parse_ks("1-3,9,2") == [1, 2, 3, 9]


def test_the_cli_is_installed():
    from importlib.metadata import entry_points

    scripts = {ep.name: ep.value for ep in entry_points(group="console_scripts")}
    assert scripts.get("paramskill-sweep") == "experiments.sweep:main"
