"""`python -m experiments.transfer`: trained sweep policies on new target arrangements and visuals.

The paper's Fig. 7/8: a policy trained on the regular grid is evaluated, without retraining, with the
targets moved (`column`, `scramble`, `clump`; `shift` translates the whole grid at random every episode)
or drawn as other objects (`ducks`). Pixel tau names a goal by where it is in the image, so it can follow
the move; index tau names a grid slot, so it cannot. There is one `lerobot-eval` per (run, condition); the
results are appended to ``<sweep>/transfer.jsonl`` (rerunning skips what is there) and
`experiments.report` shows them.

Examples:
    python -m experiments.transfer outputs/sweep/button2d                 # pixel and index, k = 9
    python -m experiments.transfer outputs/sweep/button2d --taus pixel --k 3 --conditions column,ducks
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import shlex
import shutil
import sys
from pathlib import Path

from experiments.sweep import (
    RESULTS_FILE,
    CommandFailed,
    _bin,
    append_result,
    load_results,
    read_jsonl,
    run_logged,
)
from lerobot_paramskill.cpu_share import CpuShare
from lerobot_paramskill.results import GoalGridResult

TRANSFER_FILE = "transfer.jsonl"
# condition -> the env settings it changes (lerobot-eval --env.<key>=<value>); "grid" is the training scene.
CONDITIONS: dict[str, dict[str, str]] = {
    "grid": {},
    "column": {"layout": "column"},
    "scramble": {"layout": "scramble"},
    "clump": {"layout": "clump"},
    "shift": {"layout": "shift"},
    "ducks": {"visual": "ducks"},
}


def select_runs(lines: list[dict], taus: list[str], k: int) -> list[dict]:
    """Per tau, the sweep run trained on k goals: the informative subset if it was run, else the first."""
    chosen = []
    for tau in taus:
        candidates = [r for r in lines if r["tau"] == tau and r["k"] == k]
        if not candidates:
            raise ValueError(f"the sweep has no {tau} run with k={k}: run paramskill-sweep --ks {k} first")
        candidates.sort(key=lambda r: (not r.get("informative"), r.get("subset_index") is None))
        chosen.append(candidates[0])
    return chosen


def transfer_command(line: dict, condition: str, out_dir: Path, eval_episodes: int, device: str) -> list[str]:
    env = line["preset_config"]["env"]
    changes = CONDITIONS[condition]
    return [
        _bin("lerobot-eval"),
        f"--policy.path={Path(line['train_config']).parent}",
        f"--env.type={env['type']}",
        f"--env.image_width={env['image_width']}",
        f"--env.image_height={env['image_height']}",
        f"--env.goal_repr={line['goal_repr']}",
        "--env.goals=all",
        *[f"--env.{key}={value}" for key, value in changes.items()],
        f"--eval.n_episodes={eval_episodes}",
        f"--eval.batch_size={min(10, eval_episodes)}",
        "--eval.use_async_envs=false",
        f"--output_dir={out_dir}",
        f"--policy.device={device}",
    ]


def transfer_key(line: dict) -> str:
    return f"{line['run_id']}@{line['condition']}"


def run_transfer(
    sweep_dir: Path,
    taus: list[str],
    k: int,
    conditions: list[str],
    eval_episodes: int,
    device: str = "cpu",
    runner=run_logged,
    verbose: bool = False,
) -> list[dict]:
    """Evaluate the selected runs under every condition not in transfer.jsonl yet; returns the new lines."""
    unknown = [c for c in conditions if c not in CONDITIONS]
    if unknown or not conditions:
        raise ValueError(f"conditions={conditions}: choose among {', '.join(CONDITIONS)}")
    results = list(load_results(sweep_dir / RESULTS_FILE).values())
    if not results:
        raise ValueError(f"{sweep_dir / RESULTS_FILE} holds no runs: run paramskill-sweep first")
    path = sweep_dir / TRANSFER_FILE
    done = {transfer_key(line) for line in read_jsonl(path)}
    added = []
    for run in select_runs(results, taus, k):
        for condition in conditions:
            if transfer_key({"run_id": run["run_id"], "condition": condition}) in done:
                continue
            out = sweep_dir / "transfer" / run["run_id"] / condition
            if out.exists():  # a killed evaluation: lerobot-eval output is rewritten whole
                shutil.rmtree(out)
            cmd = transfer_command(run, condition, out, eval_episodes, device)
            seconds = runner(cmd, out.parent / f"{condition}.log", verbose, CpuShare.of(1).env)
            info = json.loads((out / "eval_info.json").read_text())
            grid = GoalGridResult.from_eval_info(info, list(run["subset"]))
            if len(grid.success) != len(run["success"]):
                raise CommandFailed(f"lerobot-eval reported {sorted(grid.success)} only ({out})")
            line = {
                "run_id": run["run_id"],
                "condition": condition,
                "env": run["env"],
                "tau": run["tau"],
                "k": run["k"],
                "subset": run["subset"],
                "success": grid.success,
                **grid.summary(),
                "eval_episodes": eval_episodes,
                "eval_s": seconds,
                "command": shlex.join(cmd),
                "finished_at": dt.datetime.now(dt.UTC).isoformat(timespec="seconds"),
            }
            append_result(path, line)
            added.append(line)
            print(
                f"{run['tau']} k={run['k']} on {condition}: {line['overall']:.0f}% of all goals", flush=True
            )
    return added


def load_transfer(sweep_dir: Path) -> list[dict]:
    """transfer.jsonl's lines, the last one per (run, condition)."""
    return list({transfer_key(line): line for line in read_jsonl(sweep_dir / TRANSFER_FILE)}.values())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m experiments.transfer",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("sweep", type=Path, help=f"sweep folder holding {RESULTS_FILE}")
    parser.add_argument(
        "--taus", default="pixel,index", help="tau variants to evaluate (default pixel,index)"
    )
    parser.add_argument("--k", type=int, default=9, help="use the runs trained on k goals (default 9)")
    parser.add_argument("--conditions", default=",".join(CONDITIONS), help="comma-separated (default: all)")
    parser.add_argument("--eval-episodes", type=int, default=10, help="episodes per goal (default 10)")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--verbose", action="store_true", help="show LeRobot's output instead of logging it")
    args = parser.parse_args(argv)
    try:
        run_transfer(
            args.sweep,
            [t.strip() for t in args.taus.split(",") if t.strip()],
            args.k,
            [c.strip() for c in args.conditions.split(",") if c.strip()],
            args.eval_episodes,
            args.device,
            verbose=args.verbose,
        )
    except (ValueError, FileNotFoundError) as err:
        print(f"experiments.transfer: error: {err}", file=sys.stderr)
        return 2
    except CommandFailed as err:
        print(f"experiments.transfer: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
