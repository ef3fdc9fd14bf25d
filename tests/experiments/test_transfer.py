"""The transfer evaluation (new arrangements and visuals) without LeRobot: selection, commands, resuming."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from experiments import transfer
from experiments.sweep import GOALS, append_result


def _arg(cmd: list[str], flag: str) -> str | None:
    values = [a.split("=", 1)[1] for a in cmd if a.startswith(flag + "=")]
    return values[0] if values else None


class FakeEval:
    """Writes lerobot-eval's eval_info.json: pixel tau succeeds on every layout, index only on the grid."""

    def __init__(self):
        self.calls: list[list[str]] = []

    def __call__(self, cmd, log, verbose, env):
        self.calls.append(cmd)
        out = Path(_arg(cmd, "--output_dir"))
        moved = _arg(cmd, "--env.layout") not in (None, "grid")
        ok = _arg(cmd, "--env.goal_repr") == "pixel" or not moved
        groups = {g: {"pc_success": 100.0 if ok else 0.0, "n_episodes": 2} for g in GOALS}
        out.mkdir(parents=True)
        (out / "eval_info.json").write_text(json.dumps({"per_group": groups, "overall": {}}))
        return 2.0


@pytest.fixture
def sweep_dir(tmp_path, make_line):
    out = tmp_path / "sweep"
    for tau in ("index", "pixel"):
        for subset, informative in ((["r0c0", "r1c1", "r2c2"], False), (["r0c0", "r0c2", "r2c0"], True)):
            line = make_line(tau, subset)
            line["run_id"] += "_inf" if informative else ""
            line["informative"] = informative
            line["train_config"] = str(
                out / "runs" / line["run_id"] / "pretrained_model" / "train_config.json"
            )
            line["preset_config"] = {
                "env": {"type": "paramskill_button2d", "image_width": 80, "image_height": 60}
            }
            append_result(out / "results.jsonl", line)
    return out


def test_transfer_evaluates_each_condition_once_and_resumes(sweep_dir):
    fake = FakeEval()
    added = transfer.run_transfer(
        sweep_dir, ["pixel", "index"], 3, ["grid", "column", "ducks"], 2, runner=fake
    )
    assert len(added) == 6 and len(fake.calls) == 6
    by = {(line["tau"], line["condition"]): line["overall"] for line in added}
    assert by[("pixel", "column")] == 100.0 and by[("index", "column")] == 0.0
    assert by[("index", "grid")] == 100.0
    assert {tuple(line["subset"]) for line in added} == {("r0c0", "r0c2", "r2c0")}  # the informative run
    column = next(c for c in fake.calls if _arg(c, "--env.layout") == "column")
    assert _arg(column, "--env.goals") == "all" and _arg(column, "--eval.n_episodes") == "2"
    assert _arg(column, "--policy.path").endswith("pretrained_model")
    ducks = next(c for c in fake.calls if _arg(c, "--env.visual") == "ducks")
    assert _arg(ducks, "--env.layout") is None

    again = FakeEval()
    assert transfer.run_transfer(sweep_dir, ["pixel"], 3, ["grid", "column", "clump"], 2, runner=again) != []
    assert [_arg(c, "--env.layout") for c in again.calls] == ["clump"]
    assert len(transfer.load_transfer(sweep_dir)) == 7


def test_transfer_errors_name_the_fix(sweep_dir):
    with pytest.raises(ValueError, match="choose among"):
        transfer.run_transfer(sweep_dir, ["pixel"], 3, ["upside-down"], 2, runner=FakeEval())
    with pytest.raises(ValueError, match="--ks 5"):
        transfer.run_transfer(sweep_dir, ["pixel"], 5, ["grid"], 2, runner=FakeEval())
    assert transfer.main([str(sweep_dir.parent / "nothing"), "--k", "3"]) == 2
