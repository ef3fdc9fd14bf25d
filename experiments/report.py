"""The results report: the paper's Fig. 5 and Table 1 from a sweep's results.jsonl, the paper's values beside.

Every number in the markdown is computed here from results.jsonl (the paper's values are the only others,
and are labelled as such); the page names the sweep command that produced the runs and how long they took.

With ``--docs``, the results files it read are kept beside the page, in ``<docs folder>/data/<sweep
folder name>/``, so the page can be regenerated from the repository alone (sweep folders also hold datasets
and checkpoints, and are not committed).

Example:
    python -m experiments.report outputs/sweep/button2d --docs docs/results.md
    python -m experiments.report outputs/sweep/button2d outputs/sweep/button2d_shift --docs docs/results.md
    python -m experiments.report docs/data/*  --docs docs/results.md    # again, from the kept copies
    python -m experiments.report outputs/sweep/button2d            # markdown to stdout, figures in <out>
"""

from __future__ import annotations

import argparse
import datetime as dt
import math
import shlex
import shutil
import statistics
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from pathlib import Path

from experiments.subsets import informative_subset
from experiments.sweep import PEERS, RESULTS_FILE, TAUS, load_results
from experiments.transfer import CONDITIONS, TRANSFER_FILE, load_transfer
from sim_envs.goals import GRID_3X3, goal_name, parse_goal

FULL = 100.0 - 1e-9  # "100% on all 9 goals"

# The paper's numbers (Section IV and Table 1). "any": lowest k at which every subset tried reached 100% on
# all 9 goals; "best": Table 1, the lowest k at which some (informative) subset did.
PAPER: dict[str, dict[str, dict]] = {
    "button2d": {
        "index": {"any": 7, "best": 3, "text": "~7/9 for any subset, 3/9 for an informative subset"},
        "pixel": {"best": 2, "text": "2/9 (Table 1), comparable to or better than index"},
        "onehot": {"text": "reaches only the goals seen in training"},
        "ablated": {"text": "~11% with one training square, worse with more"},
    },
    "button": {
        "index": {"best": 6, "text": "6/9 (Table 1); trained on 3: 88% of unseen, 92% of all"},
        "pixel": {"best": 4, "text": "4/9 (Table 1)"},
    },
    "peg": {"index": {"best": 3, "text": "3/9 (Table 1)"}},
}
# The paper's claims for other arrangements (Section IV): no Table 1 values, only what it reports in words.
PAPER_LAYOUTS: dict[tuple[str, str], dict[str, dict]] = {
    ("button2d", "shift"): {
        "index": {"text": "randomly placed grid: needs vision, still reaches every goal; 50 demos suffice"},
        "pixel": {"text": "randomly placed grid: transfers"},
    },
}
ENV_TITLES = {"button2d": "2D button grid", "button": "3D button panel", "peg": "peg insertion"}


def _informative_names(k: int) -> tuple[str, ...]:
    return tuple(goal_name(g) for g in informative_subset(k, GRID_3X3))


@dataclass
class Variant:
    """The runs of one tau variant under one setting (steps, demos, eval episodes, preset size)."""

    env: str
    tau: str
    setting: tuple
    label: str = ""
    runs: list[dict] = field(default_factory=list)

    @property
    def layout(self) -> str:
        return self.setting[6]

    @property
    def paper(self) -> dict:
        """The paper's values for this variant's tau, environment and arrangement."""
        if self.layout == "grid":
            return PAPER.get(self.env, {}).get(self.tau, {})
        return PAPER_LAYOUTS.get((self.env, self.layout), {}).get(self.tau, {})

    @property
    def ks(self) -> list[int]:
        return sorted({r["k"] for r in self.runs})

    def at(self, k: int) -> list[dict]:
        return [r for r in self.runs if r["k"] == k]

    def random_at(self, k: int) -> list[float]:
        return [r["overall"] for r in self.at(k) if r.get("subset_index") is not None]

    def informative_at(self, k: int) -> float | None:
        best = _informative_names(k)
        values = [r["overall"] for r in self.at(k) if tuple(r["subset"]) == best]
        return values[0] if values else None

    def lowest_k_every_subset(self) -> int | None:
        """Lowest k from which on every subset evaluated (at that k and every larger one) reached 100% on all
        goals: the paper's "consistently ... regardless of the specific combination"."""
        full = [all(r["overall"] >= FULL for r in self.at(k)) for k in self.ks]
        return next((k for i, k in enumerate(self.ks) if all(full[i:])), None)

    def lowest_k_best_subset(self) -> int | None:
        """Lowest k at which some subset reached 100% on all goals (the paper's Table 1)."""
        return next((k for k in self.ks if any(r["overall"] >= FULL for r in self.at(k))), None)

    def lowest_k_informative(self) -> int | None:
        return next((k for k in self.ks if (v := self.informative_at(k)) is not None and v >= FULL), None)

    def has_informative(self) -> bool:
        return any(self.informative_at(k) is not None for k in self.ks)

    def seen_unseen(self) -> tuple[float, float, int]:
        """Mean seen and unseen success over the runs with unseen goals (k < 9), and their count."""
        runs = [r for r in self.runs if r["k"] < len(r["success"])]
        if not runs:
            return math.nan, math.nan, 0
        return statistics.mean(r["seen"] for r in runs), statistics.mean(r["unseen"] for r in runs), len(runs)


def group_variants(lines: list[dict]) -> dict[str, list[Variant]]:
    """{env: [Variant]} in tau order; a tau run under several settings gets one Variant per setting."""
    groups: dict[tuple, Variant] = {}
    for line in lines:
        setting = (
            line["steps"],
            line["episodes_per_goal"],
            line["eval_episodes"],
            line.get("size", "cpu"),
            tuple(line.get("train_args", [])),
            line.get("stats", "subset"),
            line.get("layout", "grid"),
        )
        key = (line["env"], line["tau"], setting)
        groups.setdefault(key, Variant(line["env"], line["tau"], setting)).runs.append(line)
    per_env: dict[str, list[Variant]] = defaultdict(list)
    order = {t: i for i, t in enumerate(TAUS)}
    env_order = {e: i for i, e in enumerate(ENV_TITLES)}  # the paper's order: the 2D grid first
    for variant in sorted(
        groups.values(), key=lambda v: (env_order.get(v.env, 99), v.env, order.get(v.tau, 99), v.setting)
    ):
        per_env[variant.env].append(variant)
    for variants in per_env.values():
        counts = defaultdict(int)
        for v in variants:
            counts[v.tau] += 1
        for v in variants:
            steps, demos, _, size, extra, stats, layout = v.setting
            detail = f" ({steps} steps, {demos} demos"
            named = [*([size] if size != "cpu" else []), *([f"{layout} layout"] if layout != "grid" else [])]
            detail += "".join(f", {x}" for x in (*named, *extra))
            detail += f", {stats} stats)" if stats != "subset" else ")"
            v.label = v.tau + (detail if counts[v.tau] > 1 else "")
    return dict(per_env)


# ------------------------------------------------------------------------------------------------ plots


def plot_fig5(env: str, variants: list[Variant], path: Path) -> Path:
    """Success on all goals vs number of training goals: median over random subsets, min-max shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, v in enumerate(variants):
        color = colors[i % len(colors)]
        # Variants at the same success would hide each other's markers: each is moved a little along k.
        dodge = (i - (len(variants) - 1) / 2) * 0.05
        ks = [k for k in v.ks if v.random_at(k)]
        if ks:
            med = [statistics.median(v.random_at(k)) for k in ks]
            low = [min(v.random_at(k)) for k in ks]
            high = [max(v.random_at(k)) for k in ks]
            xs = [k + dodge for k in ks]
            ax.plot(xs, med, "-o", color=color, label=f"{v.label} (median, random subsets)", ms=4)
            ax.fill_between(xs, low, high, color=color, alpha=0.18, lw=0)
        inf = [(k + dodge, v.informative_at(k)) for k in v.ks if v.informative_at(k) is not None]
        if any(k < 9 for k, _ in inf):  # k=9 alone: the whole grid, already on the median line
            ax.plot(
                *zip(*inf, strict=True),
                "--s",
                color=color,
                mfc="none",
                ms=6,  # hollow: a median shows through
                label=f"{v.label} (informative subset)",
            )
    ax.axhline(100 / 9, color="grey", ls=":", lw=1, label="one goal of 9 (chance)")
    ax.set_xlabel("number of training goals k (of 9)")
    ax.set_ylabel("success on all 9 goals (%)")
    ax.set_xticks(range(1, 10))
    ax.set_xlim(0.7, 9.3)
    ax.set_ylim(-3, 103)
    ax.grid(alpha=0.3)
    ax.set_title(f"{ENV_TITLES.get(env, env)}: generalisation vs training goals")
    # Below the axes: with several variants, a legend inside would hide the lines near 0%.
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=1, frameon=False)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130, bbox_inches="tight")
    plt.close(fig)
    return path


# --------------------------------------------------------------------------------------------- markdown


def pct(x: float | None) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "–"
    return f"{x:.0f}%" if abs(x - round(x)) < 0.05 else f"{x:.1f}%"


def _k(k: int | None, variant: Variant) -> str:
    if k is not None:
        return f"{k}/9"
    return f"not reached (k ≤ {max(variant.ks)} run)" if variant.ks else "–"


def _paper_k(paper: dict, key: str) -> str:
    return f"{paper[key]}/9" if key in paper else "–"


def _duration(seconds: float) -> str:
    if seconds >= 3600:
        return f"{seconds / 3600:.1f} h"
    if seconds >= 120:
        return f"{seconds / 60:.1f} min"
    return f"{seconds:.0f} s"


def _verdict(ours: int | None, paper: int | None, variant: Variant) -> str:
    """How our lowest k compares with the paper's (lower is better)."""
    if paper is None:
        return ""
    if ours is None:
        if variant.ks and max(variant.ks) < paper:
            return f"not determined: only k ≤ {max(variant.ks)} was run"
        return f"**short of the paper** (paper: {paper}/9, ours: not reached)"
    if ours < paper:
        return f"better than the paper ({ours}/9 vs {paper}/9)"
    if ours == paper:
        return f"matches the paper ({ours}/9)"
    return f"**short of the paper** ({ours}/9 vs {paper}/9)"


def _comparison(v: Variant) -> str:
    paper = v.paper
    parts = []
    if "any" in paper:
        parts.append("every subset: " + _verdict(v.lowest_k_every_subset(), paper["any"], v))
    if "best" in paper:  # Table 1 is the best subset; the informative one is said apart where it differs
        best = v.lowest_k_best_subset()
        parts.append("best subset: " + _verdict(best, paper["best"], v))
        if v.has_informative() and (informative := v.lowest_k_informative()) != best:
            parts.append("informative subset: " + _verdict(informative, paper["best"], v))
    if v.tau == "onehot":
        seen, unseen, n = v.seen_unseen()
        if n:
            parts.append(f"seen goals {pct(seen)}, unseen goals {pct(unseen)} (mean of {n} runs with k < 9)")
    if v.tau == "ablated" and v.ks:
        k1 = v.random_at(min(v.ks)) or [r["overall"] for r in v.at(min(v.ks))]
        kn = v.random_at(max(v.ks)) or [r["overall"] for r in v.at(max(v.ks))]
        parts.append(
            f"median {pct(statistics.median(k1))} at k={min(v.ks)}, {pct(statistics.median(kn))} at "
            f"k={max(v.ks)} (chance: 1 goal of 9 = 11%)"
        )
    return "; ".join(p for p in parts if p)


def busy_seconds(runs: list[dict]) -> float:
    """Wall time during which at least one of ``runs`` was going: the union of their [start, finish]
    intervals, so concurrent runs count once and a pause between sweep invocations not at all."""
    spans = sorted(
        (dt.datetime.fromisoformat(r["started_at"]), dt.datetime.fromisoformat(r["finished_at"]))
        for r in runs
    )
    total, current_start, current_end = 0.0, None, None
    for start, end in spans:
        if current_end is None or start > current_end:
            if current_end is not None:
                total += (current_end - current_start).total_seconds()
            current_start, current_end = start, end
        else:
            current_end = max(current_end, end)
    if current_end is not None:
        total += (current_end - current_start).total_seconds()
    return total


def _wall_times(runs: list[dict]) -> str:
    """Wall time of each sweep command (the union of its runs' intervals)."""
    by_command: dict[str, list[dict]] = defaultdict(list)
    for r in runs:
        by_command[r.get("sweep_command") or "(not recorded)"].append(r)
    rows = ["| sweep command | runs | at a time | wall time |", "|---|---|---|---|"]
    for command, group in sorted(by_command.items(), key=lambda item: min(r["started_at"] for r in item[1])):
        jobs = "/".join(sorted({str(r.get("host", {}).get("jobs", 1)) for r in group}))
        rows.append(f"| `{command}` | {len(group)} | {jobs} | **{_duration(busy_seconds(group))}** |")
    rows.append(f"| all of the above | {len(runs)} | | **{_duration(busy_seconds(runs))}** |")
    return "\n".join(rows)


def env_section(env: str, variants: list[Variant], figure_link: str) -> str:
    runs = [r for v in variants for r in v.runs]
    lines = [f"## {ENV_TITLES.get(env, env)} (`{env}`)", ""]
    # settings and time
    lines.append(
        "| variant | runs | lerobot-train steps | demos per goal | eval episodes per goal "
        "| normalisation stats | preset |"
    )
    lines.append("|---|---|---|---|---|---|---|")
    for v in variants:
        presets = sorted({r.get("preset", "") for r in v.runs})
        stats = "training subset" if v.setting[5] == "subset" else "whole recording"
        lines.append(
            f"| {v.label} | {len(v.runs)} | {v.setting[0]} | {v.setting[1]} | {v.setting[2]} | {stats} | "
            f"{', '.join(f'`{p}`' for p in presets)} |"
        )
    train = sum(r["train_s"] for r in runs)
    evaluation = sum(r["eval_s"] for r in runs)
    record = {r["dataset"]["root"]: r.get("record_s") or 0.0 for r in runs}
    starts = sorted(r["started_at"] for r in runs)
    ends = sorted(r["finished_at"] for r in runs)
    per_run = [r["train_s"] + r["eval_s"] for r in runs]
    cpus = sorted({str(r.get("host", {}).get("cpus", "?")) for r in runs})
    lines += [
        "",
        f"Time ({len(runs)} runs on a {'/'.join(cpus)}-CPU machine): training {_duration(train)}, "
        f"evaluation {_duration(evaluation)}, recording {_duration(sum(record.values()))} "
        f"({len(record)} datasets, recorded once and shared); per run (train + eval) median "
        f"{_duration(statistics.median(per_run))}, "
        f"range {_duration(min(per_run))}–{_duration(max(per_run))}. "
        f"First run started {starts[0]}, last finished {ends[-1]}.",
        "",
        _wall_times(runs),
        "",
        f"![success vs number of training goals]({figure_link})",
        "",
        "Success on all 9 goals against the number of training goals k: lines are the median over the random "
        "subsets, shading their range (min–max), dashed lines the informative subset "
        "(`experiments.subsets.informative_subset`).",
        "",
        "### Lowest number of training goals with 100% on all 9 goals (Table 1 analogue)",
        "",
        "| variant | ours: every subset | *paper: every subset* | ours: best subset "
        "| ours: informative subset | *paper: best subset (Table 1)* | *paper, in words* | comparison |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for v in variants:
        paper = v.paper
        informative = _k(v.lowest_k_informative(), v) if v.has_informative() else "not run"
        lines.append(
            f"| {v.label} | {_k(v.lowest_k_every_subset(), v)} | {_paper_k(paper, 'any')} | "
            f"{_k(v.lowest_k_best_subset(), v)} | {informative} | {_paper_k(paper, 'best')} | "
            f"{paper.get('text', '–')} | {_comparison(v)} |"
        )
    lines += [
        "",
        "*Every subset*: the lowest k from which on every subset tried (at that k and all larger ones) "
        "reached 100% on all 9 goals. *Best subset*: the lowest k at which at least one subset did (what the "
        "paper's Table 1 reports). *Informative subset*: the lowest k at which the informative subset did.",
        "",
        "### Success on all 9 goals per k",
        "",
        "Median [min–max] over the random subsets (number of subsets); informative subset after the bar.",
        "",
        "| k | " + " | ".join(v.label for v in variants) + " |",
        "|---|" + "---|" * len(variants),
    ]
    for k in sorted({k for v in variants for k in v.ks}):
        cells = []
        for v in variants:
            rnd, inf = v.random_at(k), v.informative_at(k)
            cell = (
                f"{pct(statistics.median(rnd))} [{pct(min(rnd))}–{pct(max(rnd))}] ({len(rnd)})"
                if rnd
                else "–"
            )
            if inf is not None:
                cell += f" \\| inf. {pct(inf)}"
            cells.append(cell)
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    if any(v.has_informative() for v in variants):
        lines += ["", _informative_vs_random(variants)]
    lines += ["", span_section(variants)]
    if shortfall := shortfall_section(variants):
        lines += ["", shortfall]
    lines += [
        "",
        "### Seen and unseen goals",
        "",
        "| variant | runs with k < 9 | seen goals (mean) | unseen goals (mean) |",
        "|---|---|---|---|",
    ]
    for v in variants:
        seen, unseen, n = v.seen_unseen()
        lines.append(f"| {v.label} | {n} | {pct(seen)} | {pct(unseen)} |")
    lines += [
        "",
        "<details><summary>Every run</summary>",
        "",
        "| variant | k | training goals | informative | all 9 | seen | unseen | train | eval |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for v in variants:
        for r in sorted(v.runs, key=lambda r: (r["k"], r["subset"])):
            informative = "yes" if tuple(r["subset"]) == _informative_names(r["k"]) else ""
            lines.append(
                f"| {v.label} | {r['k']} | {','.join(r['subset'])} | {informative} | {pct(r['overall'])} | "
                f"{pct(r['seen'])} | {pct(r['unseen'])} | "
                f"{_duration(r['train_s'])} | {_duration(r['eval_s'])} |"
            )
    lines += ["", "</details>", ""]
    return "\n".join(lines)


def spans_grid(subset: list[str]) -> bool:
    """Whether the training goals span both grid axes (not all on one row, column or diagonal line)."""
    points = [parse_goal(name) for name in subset]
    (r0, c0), rest = points[0], points[1:]
    # collinear iff every cross product with the first displacement vanishes
    if len(rest) < 2:
        return False
    (dr, dc) = (rest[0][0] - r0, rest[0][1] - c0)
    return any(dr * (c - c0) - dc * (r - r0) != 0 for r, c in rest[1:])


def span_section(variants: list[Variant]) -> str:
    """Success of spanning vs collinear training subsets, the reason a linear goal path generalises or not."""
    rows = []
    for v in variants:
        runs = [r for r in v.runs if 2 <= r["k"] < len(r["success"])]
        spanning = [r["overall"] for r in runs if spans_grid(r["subset"])]
        collinear = [r["overall"] for r in runs if not spans_grid(r["subset"])]
        full = sum(x >= FULL for x in spanning)

        def cell(values: list[float]) -> str:
            return f"{pct(statistics.median(values))} ({len(values)})" if values else "–"

        rows.append(
            f"| {v.label} | {cell(spanning)} | {full} of {len(spanning)} | {cell(collinear)} | "
            f"{sum(x >= FULL for x in collinear)} of {len(collinear)} |"
        )
    return "\n".join(
        [
            "### Why some subsets fail: training goals that span the grid",
            "",
            "The CPU presets predict the final pose through a linear path from tau "
            "(`aux_goal_skip`). Goals on one line (a row, a column or a diagonal) determine that map "
            "only along their line, so a policy trained on them reaches that line's goals and no "
            "others; goals that span both axes determine it everywhere. Runs with 2 <= k < 9, success "
            "on all 9 goals:",
            "",
            "| variant | spanning subsets: median (runs) | spanning: 100% on all 9 "
            "| collinear subsets: median (runs) | collinear: 100% on all 9 |",
            "|---|---|---|---|---|",
            *rows,
        ]
    )


def shortfall_section(variants: list[Variant]) -> str:
    """Where a variant needs more training goals than the paper's Table 1: what was run at the paper's k,
    and whether those subsets all lie on one line (the reason the span table gives). Empty if none."""
    rows, paper_ks = [], set()
    for v in variants:
        paper, ours = v.paper.get("best"), v.lowest_k_best_subset()
        if paper is None or (ours is not None and ours <= paper) or paper not in v.ks:
            continue
        paper_ks.add(paper)
        runs = v.at(paper)
        on_a_line = sum(not spans_grid(r["subset"]) for r in runs)
        best = max(r["overall"] for r in runs)
        rows.append(
            f"| {v.label} | {paper}/9 | {_k(ours, v)} | {len(runs)} | {pct(best)} | "
            f"{on_a_line} of {len(runs)} |"
        )
    if not rows:
        return ""
    lines = [
        "### Short of the paper: what was run at the paper's number of goals",
        "",
        "| variant | *paper: best subset* | ours: best subset | subsets run at the paper's k "
        "| best of them, all 9 goals | of them on one line |",
        "|---|---|---|---|---|---|",
        *rows,
    ]
    if 2 in paper_ks:
        lines += [
            "",
            "Any two goals lie on one line, so at k = 2 every subset is collinear, and the span table "
            "above shows collinear subsets reaching only their own line's goals through the linear goal "
            "path. `image_goal_map` reads the goal's position from the image instead, which a line does not "
            "limit; its row, where present, shows how far that got.",
        ]
    return "\n".join(lines)


def _informative_vs_random(variants: list[Variant]) -> str:
    """Per variant: at how many k the informative subset beat / tied / lost to the random subsets' median."""
    parts = []
    for v in variants:
        ks = [k for k in v.ks if k < len(v.at(k)[0]["success"])]  # k=9: a single subset, nothing to compare
        pairs = [(v.informative_at(k), v.random_at(k)) for k in ks]
        pairs = [(i, statistics.median(r)) for i, r in pairs if i is not None and r]
        if not pairs:
            continue
        wins = sum(i > m + 1e-9 for i, m in pairs)
        ties = sum(abs(i - m) <= 1e-9 for i, m in pairs)
        parts.append(
            f"{v.label}: above the random median at {wins} of {len(pairs)} k, equal at {ties}, "
            f"below at {len(pairs) - wins - ties}"
        )
    return "Informative vs random subsets — " + ("; ".join(parts) if parts else "no k with both") + "."


def transfer_section(lines: list[dict]) -> str:
    """The Fig. 7/8 analogue: success on all goals of policies trained on the grid, per new condition."""
    conditions = [c for c in CONDITIONS if any(line["condition"] == c for line in lines)]
    runs: dict[str, dict[str, dict]] = defaultdict(dict)
    for line in lines:
        runs[line["run_id"]][line["condition"]] = line
    order = {t: i for i, t in enumerate(TAUS)}
    rows = sorted(runs.values(), key=lambda by: (order.get(next(iter(by.values()))["tau"], 99), min(by)))
    out = [
        "## Transfer to new target arrangements and visuals (Fig. 7/8 analogue)",
        "",
        "Policies trained on the regular grid, evaluated without retraining with the targets moved "
        "(`column`, `scramble`, `clump`; `shift` translates the whole grid at random every episode) or drawn "
        "as ducks. Cells: success on all 9 goals. *Paper*: pixel tau transfers to every one of these; "
        "index tau names a grid slot and cannot follow moved targets.",
        "",
        "| tau | k | training goals | " + " | ".join(conditions) + " |",
        "|---|---|---|" + "---|" * len(conditions),
    ]
    for by in rows:
        first = next(iter(by.values()))
        cells = [pct(by[c]["overall"]) if c in by else "–" for c in conditions]
        out.append(
            f"| {first['tau']} | {first['k']} | {','.join(first['subset'])} | " + " | ".join(cells) + " |"
        )
    commands = sorted({line["command"].split(" --output_dir")[0] for line in lines})
    out += ["", f"{len(lines)} evaluations by `python -m experiments.transfer`; e.g. `{commands[0]}`.", ""]
    return "\n".join(out)


PEER_TITLES = {"act": "ACT", "diffusion": "Diffusion Policy", "index": "ParamSkill (index tau)"}


def _samples_per_s(line: dict) -> float:
    """Training samples per second of lerobot-train wall time (start-up included)."""
    return line["steps"] * line["preset_config"]["batch_size"] / line["train_s"]


def peer_section(peer_lines: list[dict], ours: list[dict]) -> str:
    """LeRobot's ACT and Diffusion Policy beside ParamSkill (index tau) on the same training goals."""
    subsets = {(line["env"], line.get("layout", "grid"), tuple(line["subset"])) for line in peer_lines}
    ours = [
        line
        for line in ours
        if line["tau"] == "index"
        and (line["env"], line.get("layout", "grid"), tuple(line["subset"])) in subsets
    ]
    order = {t: i for i, t in enumerate(("index", *PEERS))}
    rows = sorted(peer_lines + ours, key=lambda r: (r["k"], tuple(r["subset"]), order[r["tau"]], r["steps"]))
    out = [
        "## LeRobot's own policies on the same goals",
        "",
        "ACT and Diffusion Policy as LeRobot ships them, trained by the same `lerobot-train` on the same "
        "demonstrations (recorded with `--goal-env-state`, so index tau reaches them as "
        "`observation.environment_state`) and evaluated by the same `lerobot-eval` on all 9 goals. They "
        "see the RGB camera and the EE history; their presets (`configs/button2d_act_cpu.json`, "
        "`configs/button2d_diffusion_cpu.json`) train from scratch with action chunks sized to the 60-step "
        "episodes. Training speed: samples per second of `lerobot-train` wall time, start-up included. "
        "The seen column tells learning from generalising: a policy below 100% on its own training goals "
        "has not finished learning them, whatever its unseen column says.",
        "",
        "| policy | k | training goals | steps x batch | train time | samples/s | seen | unseen | all 9 |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        batch = r["preset_config"]["batch_size"]
        out.append(
            f"| {PEER_TITLES[r['tau']]} | {r['k']} | {','.join(r['subset'])} | {r['steps']} x {batch} | "
            f"{_duration(r['train_s'])} | {_samples_per_s(r):.0f} | {pct(r['seen'])} | {pct(r['unseen'])} | "
            f"{pct(r['overall'])} |"
        )
    commands = sorted({r.get("sweep_command") or "(not recorded)" for r in peer_lines})
    out += ["", "Peer runs: " + "; ".join(f"`{c}`" for c in commands) + ".", ""]
    return "\n".join(out)


def build_report(
    results: Path | list[Path], figures_dir: Path, figure_prefix: str, report_command: str
) -> str:
    """The whole markdown page from one or more results.jsonl; writes one figure per environment."""
    files = [results] if isinstance(results, Path) else list(results)
    everything = [line for path in files for line in load_results(path).values()]
    if not everything:
        raise ValueError(f"{', '.join(map(str, files))} hold(s) no results: run paramskill-sweep first")
    lines = [line for line in everything if line["tau"] not in PEERS]
    peer_lines = [line for line in everything if line["tau"] in PEERS]
    per_env = group_variants(lines)
    commands = sorted({r.get("sweep_command") or "(not recorded)" for r in lines})
    page = [
        "# Results",
        "",
        f"Generated by `{report_command}` from {', '.join(f'`{p}`' for p in files)} "
        f"({len(everything)} runs); do not edit by hand. Every number below comes from those files, except "
        "those labelled *paper* (the paper's own, Section IV and Table 1).",
        "",
        "The runs were produced by:",
        "",
        *[f"```bash\n{c}\n```" for c in commands],
        "",
        "Demonstrations are recorded once per goal representation, all 9 goals; each run selects its "
        "training goals' episodes with `--dataset.episodes`, trains with `lerobot-train` and evaluates every "
        "goal with `lerobot-eval`. The exact commands of every run are in its results.jsonl line.",
        "",
    ]
    for env, variants in per_env.items():
        figure = figures_dir / f"fig5_{env}.png"
        plot_fig5(env, [v for v in variants if v.layout == "grid"], figure)
        page.append(env_section(env, variants, f"{figure_prefix}{figure.name}"))
    transferred = [line for path in files for line in load_transfer(path.parent)]
    if transferred:
        page.append(transfer_section(transferred))
    if peer_lines:
        page.append(peer_section(peer_lines, lines))
    return "\n".join(page)


def keep_results(results: list[Path], data_dir: Path) -> list[Path]:
    """Copy each sweep's results.jsonl (and transfer.jsonl) to ``data_dir/<sweep folder name>/``; returns
    the kept results files. Sweeps are told apart by folder name, so two of the same name are an error."""
    names = [path.parent.resolve().name for path in results]
    if len(set(names)) != len(names):
        raise ValueError(f"sweep folders must have distinct names to be kept in {data_dir}: {names}")
    kept = []
    for path, name in zip(results, names, strict=True):
        if not path.exists():
            raise ValueError(f"{path} does not exist: run paramskill-sweep --out {path.parent} first")
        target = data_dir / name
        target.mkdir(parents=True, exist_ok=True)
        for source in (path, path.parent / TRANSFER_FILE):
            copy = target / source.name
            if source.exists() and source.resolve() != copy.resolve():
                shutil.copyfile(source, copy)
        kept.append(target / path.name)
    return kept


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(
        prog="python -m experiments.report",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument(
        "out", type=Path, nargs="+", help=f"sweep folder(s) holding {RESULTS_FILE} (or the files themselves)"
    )
    parser.add_argument(
        "--docs", type=Path, help="write the markdown here (figures go to its figures/ folder)"
    )
    parser.add_argument(
        "--figures", type=Path, help="figure folder (default: next to --docs, or <out>/figures)"
    )
    args = parser.parse_args(argv)
    results = [out if out.suffix == ".jsonl" else out / RESULTS_FILE for out in args.out]
    if args.figures is not None:
        figures = args.figures
    elif args.docs is not None:
        figures = args.docs.parent / "figures"
    else:
        figures = results[0].parent / "figures"
    if args.docs is not None:
        try:
            prefix = figures.resolve().relative_to(args.docs.parent.resolve()).as_posix() + "/"
        except ValueError:
            prefix = figures.resolve().as_posix() + "/"
    else:
        prefix = figures.as_posix() + "/"
    try:
        if args.docs is not None:
            results = keep_results(results, args.docs.parent / "data")
            argv = [*(r.parent.as_posix() for r in results), "--docs", args.docs.as_posix()]
            if args.figures is not None:
                argv += ["--figures", args.figures.as_posix()]
        command = shlex.join(["python", "-m", "experiments.report", *argv])
        markdown = build_report(results, figures, prefix, command)
    except (OSError, ValueError, KeyError) as err:
        print(f"experiments.report: error: {err!r}", file=sys.stderr)
        return 2
    if args.docs is None:
        print(markdown)
    else:
        args.docs.parent.mkdir(parents=True, exist_ok=True)
        args.docs.write_text(markdown)
        print(f"wrote {args.docs} and {figures}/fig5_*.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
