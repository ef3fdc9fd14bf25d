"""`paramskill-results`: the goal grid of a `lerobot-eval` run, seen goals marked, as a table and a heat-map.

Example:
    paramskill-results outputs/eval/eval_info.json --train-goals r0c0,r0c2,r2c0 --png outputs/eval/grid.png
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass
from pathlib import Path

from sim_envs.goals import goal_name, resolve_goals


@dataclass(frozen=True)
class GoalGridResult:
    """Per-goal success (percent) of one evaluation, and which goals the policy was trained on."""

    success: dict[str, float]
    episodes: dict[str, int]
    train_goals: frozenset[str]

    @classmethod
    def from_eval_info(cls, eval_info: dict, train_goals: list[str]) -> GoalGridResult:
        """Read `lerobot-eval`'s `eval_info.json` (one task group per goal, as our env types create)."""
        groups = eval_info["per_group"]
        success, episodes = {}, {}
        for name, metrics in groups.items():
            _cell(name)  # a clear error for results of a non-paramskill env
            success[name] = float(metrics["pc_success"])
            episodes[name] = int(metrics["n_episodes"])
        return cls(success, episodes, frozenset(goal_name(g) for g in train_goals))

    @property
    def shape(self) -> tuple[int, int]:
        goals = [_cell(name) for name in self.success]
        return max(r for r, _ in goals) + 1, max(c for _, c in goals) + 1

    def mean(self, names) -> float:
        values = [self.success[n] for n in names]
        return sum(values) / len(values) if values else math.nan

    @property
    def seen(self) -> list[str]:
        return sorted(n for n in self.success if n in self.train_goals)

    @property
    def unseen(self) -> list[str]:
        return sorted(n for n in self.success if n not in self.train_goals)

    def summary(self) -> dict[str, float]:
        return {
            "overall": self.mean(list(self.success)),
            "seen": self.mean(self.seen),
            "unseen": self.mean(self.unseen),
        }

    def table(self) -> str:
        """The grid as text: each cell is a goal's success, `*` marks goals seen in training."""
        rows, cols = self.shape
        lines = ["      " + "".join(f"  col {c}  " for c in range(cols))]
        for r in range(rows):
            cells = []
            for c in range(cols):
                name = f"r{r}c{c}"
                if name not in self.success:
                    cells.append(f"{'-':^9}")
                    continue
                mark = "*" if name in self.train_goals else " "
                cells.append(f" {self.success[name]:5.1f}%{mark} ")
            lines.append(f"row {r} " + "".join(cells))
        stats = self.summary()
        lines.append(
            "(* = goal seen in training; cell = success over "
            f"{min(self.episodes.values())}-{max(self.episodes.values())} episodes)"
        )
        lines.append(
            f"overall {stats['overall']:.1f}%  |  seen {stats['seen']:.1f}% ({len(self.seen)} goals)  |  "
            f"unseen {stats['unseen']:.1f}% ({len(self.unseen)} goals)"
        )
        return "\n".join(lines)

    def save_heatmap(self, path: Path, title: str = "") -> Path:
        """A PNG of the goal grid: colour = success, seen goals outlined."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Rectangle

        rows, cols = self.shape
        grid = [[self.success.get(f"r{r}c{c}", math.nan) for c in range(cols)] for r in range(rows)]
        fig, ax = plt.subplots(figsize=(1.3 * cols + 1.5, 1.3 * rows + 1.0))
        image = ax.imshow(grid, vmin=0, vmax=100, cmap="RdYlGn")
        for r in range(rows):
            for c in range(cols):
                name = f"r{r}c{c}"
                if name not in self.success:
                    continue
                ax.text(c, r, f"{self.success[name]:.0f}%", ha="center", va="center", fontsize=12)
                if name in self.train_goals:
                    ax.add_patch(Rectangle((c - 0.5, r - 0.5), 1, 1, fill=False, lw=3, ec="black"))
        stats = self.summary()
        ax.set_title(
            title or f"unseen {stats['unseen']:.0f}%, seen {stats['seen']:.0f}% (outlined = trained)"
        )
        ax.set_xticks(range(cols), [f"col {c}" for c in range(cols)])
        ax.set_yticks(range(rows), [f"row {r}" for r in range(rows)])
        fig.colorbar(image, ax=ax, label="success %")
        fig.tight_layout()
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=120)
        plt.close(fig)
        return path


def _cell(name: str) -> tuple[int, int]:
    """(row, col) of a goal name such as "r0c2"; any grid size (the 4x4 button panel included)."""
    match = re.fullmatch(r"r(\d+)c(\d+)", name)
    if match is None:
        raise ValueError(f"task group {name!r} is not a goal name like 'r0c2': was this a paramskill env?")
    return int(match.group(1)), int(match.group(2))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="paramskill-results", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("eval_info", type=Path, help="eval_info.json written by lerobot-eval")
    parser.add_argument("--train-goals", default="", help="goals the policy was trained on, e.g. r0c0,r2c2")
    parser.add_argument("--png", type=Path, help="also save the heat-map here")
    parser.add_argument("--title", default="")
    args = parser.parse_args(argv)
    try:
        eval_info = json.loads(args.eval_info.read_text())
        train_goals = resolve_goals(args.train_goals) if args.train_goals else []
        result = GoalGridResult.from_eval_info(eval_info, train_goals)
    except (OSError, ValueError, KeyError) as err:
        print(f"paramskill-results: error: cannot read {args.eval_info}: {err!r}", file=sys.stderr)
        return 2
    print(result.table())
    if args.png:
        print(f"heat-map: {result.save_heatmap(args.png, args.title)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
