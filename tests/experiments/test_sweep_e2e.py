"""The results pipeline for real at a tiny size: sweep (record, train, evaluate), resume, transfer, report.

It runs in CI (about 40 s): every stage of `docs/results.md` is exercised with LeRobot's own loops.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from experiments.sweep import GOALS

BIN = Path(sys.executable).parent


def _run(cmd: list[str]) -> subprocess.CompletedProcess:
    result = subprocess.run(cmd, capture_output=True, text=True, timeout=1800)
    assert result.returncode == 0, f"{cmd[0]} failed:\n{result.stdout[-3000:]}\n{result.stderr[-4000:]}"
    return result


def test_tiny_sweep_end_to_end_then_resume_then_transfer_then_report(tmp_path):
    out = tmp_path / "sweep"
    sweep = [
        str(BIN / "paramskill-sweep"),
        "--out",
        str(out),
        "--env",
        "button2d",
        "--taus",
        "index",
        "--ks",
        "1",
        "--subsets-per-k",
        "1",
        "--episodes-per-goal",
        "2",
        "--steps",
        "10",
        "--eval-episodes",
        "1",
    ]
    first = _run(sweep)
    assert "lerobot-train" in first.stdout and "lerobot-eval" in first.stdout  # the commands are shown
    lines = [json.loads(t) for t in (out / "results.jsonl").read_text().splitlines()]
    assert len(lines) == 1
    line = lines[0]
    assert line["k"] == 1 and line["tau"] == "index" and line["steps"] == 10
    assert sorted(line["success"]) == GOALS and set(line["eval_n_episodes"].values()) == {1}
    assert line["train_episodes"] == 2 and line["train_s"] > 0 and line["eval_s"] > 0
    assert Path(line["train_config"]).exists()
    train_config = json.loads(Path(line["train_config"]).read_text())
    assert train_config["steps"] == 10 and len(train_config["dataset"]["episodes"]) == 2

    again = _run(sweep)
    assert "1 already in" in again.stdout and "lerobot-train" not in again.stdout
    assert len((out / "results.jsonl").read_text().splitlines()) == 1

    transfer = [sys.executable, "-m", "experiments.transfer", str(out), "--taus", "index", "--k", "1"]
    _run([*transfer, "--conditions", "column", "--eval-episodes", "1"])
    moved = json.loads((out / "transfer.jsonl").read_text())
    assert moved["condition"] == "column" and sorted(moved["success"]) == GOALS
    assert "--env.layout=column" in moved["command"]

    docs = tmp_path / "docs" / "results.md"
    _run([sys.executable, "-m", "experiments.report", str(out), "--docs", str(docs)])
    text = docs.read_text()
    assert "paramskill-sweep --out" in text and "](figures/fig5_button2d.png)" in text
    assert "## Transfer to new target arrangements" in text
    assert (tmp_path / "docs" / "figures" / "fig5_button2d.png").stat().st_size > 5000
