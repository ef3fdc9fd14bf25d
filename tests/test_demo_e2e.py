"""The README's main job, at its embedded defaults: >= 90% on the 6 unseen goals from 3 training goals."""

import json
import subprocess
import sys

import pytest

from lerobot_paramskill.demo import TRAIN_GOALS
from lerobot_paramskill.results import GoalGridResult


@pytest.mark.slow
def test_main_job_generalises_to_unseen_goals(tmp_path):
    out = tmp_path / "demo"
    result = subprocess.run(
        [sys.executable, "-m", "lerobot_paramskill.demo", "--output-dir", str(out)],
        capture_output=True,
        text=True,
        timeout=1800,
    )
    assert result.returncode == 0, result.stderr[-4000:]
    eval_info = json.loads((out / "eval" / "eval_info.json").read_text())
    grid = GoalGridResult.from_eval_info(eval_info, TRAIN_GOALS.split(","))
    assert len(grid.unseen) == 6
    assert grid.summary()["unseen"] >= 90.0, grid.table()
    assert (out / "goal_grid.png").stat().st_size > 1000
    assert "unseen" in result.stdout and list((out / "eval" / "videos").glob("*/*.mp4"))
