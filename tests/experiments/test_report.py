"""The report from a small hand-made results.jsonl: figure written, Table 1 values and comparisons right."""

from __future__ import annotations

import json

import pytest

from experiments import report
from experiments.sweep import GOALS

ALL = {g: 100.0 for g in GOALS}


def _partial(value: float) -> dict[str, float]:
    return {g: (100.0 if i else value) for i, g in enumerate(GOALS)}


@pytest.fixture
def results(tmp_path, make_line):
    """index: random subsets reach 100% everywhere from k=7, one of them at k=3, the informative one at k=3;
    onehot: only the seen goals; ablated: near chance."""
    lines = [
        make_line("index", ["r1c1"], subset_index=0),
        make_line("index", ["r0c0"], subset_index=1),
        make_line("index", ["r0c0", "r0c1", "r0c2"], _partial(50.0), subset_index=0),
        make_line("index", ["r0c0", "r1c1", "r2c2"], ALL, subset_index=1),
        make_line("index", ["r0c0", "r0c2", "r2c0"], ALL, subset_index=None),  # informative k=3
        make_line("index", GOALS[:7], ALL, subset_index=0),
        make_line("index", GOALS[2:], ALL, subset_index=1),
        make_line("index", GOALS, ALL, subset_index=0),
        make_line("onehot", ["r0c0"], subset_index=0),
        make_line("onehot", ["r0c0", "r1c1", "r2c2"], subset_index=0),
        make_line("onehot", GOALS, ALL, subset_index=0),
        make_line("ablated", ["r0c0"], {g: (100.0 if g == "r0c0" else 0.0) for g in GOALS}, subset_index=0),
        make_line("ablated", GOALS, {g: 0.0 for g in GOALS}, subset_index=0, train_s=100.0),
    ]
    path = tmp_path / "sweep" / "results.jsonl"
    path.parent.mkdir()
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    return path


def test_table_values(results):
    variants = report.group_variants(list(report.load_results(results).values()))["button2d"]
    by_tau = {v.tau: v for v in variants}
    assert [v.tau for v in variants] == ["index", "onehot", "ablated"]
    index = by_tau["index"]
    assert index.ks == [1, 3, 7, 9]
    assert index.lowest_k_every_subset() == 7
    assert index.lowest_k_best_subset() == 3
    assert index.lowest_k_informative() == 3
    assert index.random_at(3) == [pytest.approx(100 * 8.5 / 9), 100.0]  # the informative run is not random
    assert index.informative_at(1) == pytest.approx(100 / 9)  # k=1: the centre, drawn as a random subset
    assert by_tau["onehot"].lowest_k_every_subset() == 9
    assert by_tau["onehot"].has_informative()  # k=9: the whole grid is also the informative subset
    seen, unseen, n = by_tau["onehot"].seen_unseen()
    assert (seen, unseen, n) == (100.0, 0.0, 2)
    assert by_tau["ablated"].lowest_k_best_subset() is None


def test_every_subset_means_from_that_k_on(make_line):
    lines = [
        make_line("index", GOALS[:3], ALL, subset_index=0),  # all subsets full at k=3 ...
        make_line("index", GOALS[:5], _partial(0.0), subset_index=0),  # ... but not at k=5
        make_line("index", GOALS[:6], ALL, subset_index=0),
    ]
    (variant,) = report.group_variants(lines)["button2d"]
    assert variant.lowest_k_every_subset() == 6 and variant.lowest_k_best_subset() == 3


def test_report_markdown_and_figure(results, tmp_path):
    docs = tmp_path / "docs" / "results.md"
    assert report.main([str(results.parent), "--docs", str(docs)]) == 0
    figure = tmp_path / "docs" / "figures" / "fig5_button2d.png"
    assert figure.stat().st_size > 5000
    text = docs.read_text()
    assert "](figures/fig5_button2d.png)" in text
    assert "paramskill-sweep --out outputs/sweep/test" in text  # the command that produced the runs
    assert "python -m experiments.report" in text  # and the one that produced the page
    table1 = text.split("### Lowest number of training goals")[1].split("###")[0]
    rows = {line.split("|")[1].strip(): line for line in table1.splitlines() if line.startswith("| ")}
    index_row = [c.strip() for c in rows["index"].split("|")]
    # variant, ours every, paper every, ours best, ours informative, paper best, words, comparison
    assert index_row[2:7] == ["7/9", "7/9", "3/9", "3/9", "3/9"]
    assert "matches the paper (7/9)" in rows["index"] and "matches the paper (3/9)" in rows["index"]
    assert "seen goals 100%, unseen goals 0%" in text
    assert "median 11.1% at k=1, 0% at k=9" in text
    assert "not reached (k ≤ 9 run)" in rows["ablated"]
    # times: 13 runs, train 12 x 200 s + 100 s, eval 13 x 40 s
    assert "Time (13 runs on a 2-CPU machine): training 41.7 min, evaluation 8.7 min" in text
    # informative vs random: k=3 above, k=1 tied (the centre was drawn), k=9 left out (a single subset)
    assert "index: above the random median at 1 of 2 k, equal at 1" in text


def test_the_docs_keep_their_results_and_regenerate_from_them(results, tmp_path):
    (results.parent / "transfer.jsonl").write_text("")
    docs = tmp_path / "docs" / "results.md"
    assert report.main([str(results.parent), "--docs", str(docs)]) == 0
    kept = tmp_path / "docs" / "data" / "sweep"
    assert (kept / "results.jsonl").read_text() == results.read_text()
    assert (kept / "transfer.jsonl").exists()
    first = docs.read_text()
    assert f"python -m experiments.report {kept.as_posix()} --docs {docs.as_posix()}" in first
    results.unlink()  # the sweep folder is gone: the kept copy is enough
    assert report.main([str(kept), "--docs", str(docs)]) == 0
    assert docs.read_text() == first


def test_a_missing_sweep_is_an_error_that_writes_nothing(tmp_path, capsys):
    docs = tmp_path / "docs" / "results.md"
    assert report.main([str(tmp_path / "nowhere"), "--docs", str(docs)]) == 2
    assert "run paramskill-sweep --out" in capsys.readouterr().err
    assert not docs.exists()


def test_report_shows_the_wall_time_and_the_transfer_table(results):
    def cond(run_id, tau, condition, overall):
        return {
            "run_id": run_id,
            "condition": condition,
            "tau": tau,
            "k": 9,
            "subset": GOALS,
            "overall": overall,
            "command": f"lerobot-eval --env.layout={condition} --output_dir=x",
        }

    lines = [
        cond("p9", "pixel", "grid", 100.0),
        cond("p9", "pixel", "column", 95.0),
        cond("i9", "index", "grid", 100.0),
        cond("i9", "index", "column", 11.1),
    ]
    (results.parent / "transfer.jsonl").write_text("".join(json.dumps(line) + "\n" for line in lines))
    text = report.build_report(results, results.parent / "fig", "fig/", "python -m experiments.report x")
    # every fixture run started 10:00 and finished 10:04
    assert "| `paramskill-sweep --out outputs/sweep/test` | 13 | 1 | **4.0 min** |" in text
    section = text.split("## Transfer to new target arrangements")[1]
    rows = [line for line in section.splitlines() if line.startswith("| ") and "---" not in line]
    assert rows[0].startswith("| tau | k | training goals | grid | column |")
    assert rows[1].startswith("| index | 9 |") and rows[1].endswith("| 100% | 11.1% |")
    assert rows[2].endswith("| 100% | 95% |")


def test_busy_time_counts_concurrent_runs_once_and_skips_pauses(make_line):
    def run(start, end):
        line = make_line("index", ["r0c0"])
        line["started_at"], line["finished_at"] = (
            f"2026-12-12T10:{start}:00+00:00",
            f"2026-12-12T10:{end}:00+00:00",
        )
        return line

    # 00-04 and 02-06 overlap (6 min), a pause, then 30-31 (1 min)
    assert report.busy_seconds([run("30", "31"), run("02", "06"), run("00", "04")]) == 7 * 60


@pytest.mark.parametrize(
    ("subset", "spans"),
    [
        (["r0c0", "r0c2"], False),
        (["r0c1", "r1c1", "r2c1"], False),
        (["r0c0", "r1c1", "r2c2"], False),
        (["r0c0", "r0c2", "r2c0"], True),
        (["r1c1", "r1c2", "r2c0"], True),
        (GOALS, True),
    ],
)
def test_spanning_subsets(subset, spans):
    assert report.spans_grid(subset) is spans


def test_other_arrangements_are_compared_with_what_the_paper_says_of_them(tmp_path, make_line):
    grid, shifted = make_line("index", GOALS, ALL), make_line("index", GOALS, _partial(0.0))
    shifted["layout"], shifted["run_id"] = "shift", shifted["run_id"] + "_shift"
    variants = {v.layout: v for v in report.group_variants([grid, shifted])["button2d"]}
    assert variants["shift"].label == "index (1500 steps, 50 demos, shift layout)"
    assert "randomly placed grid" in variants["shift"].paper["text"] and "any" not in variants["shift"].paper
    assert variants["grid"].paper["any"] == 7
    path = tmp_path / "results.jsonl"
    path.write_text(json.dumps(grid) + "\n" + json.dumps(shifted) + "\n")
    text = report.build_report(path, tmp_path / "fig", "fig/", "python -m experiments.report x")
    table1 = text.split("### Lowest number of training goals")[1].split("###")[0]
    shift_row = next(r for r in table1.splitlines() if r.startswith("| index (1500 steps, 50 demos, shift"))
    assert "7/9" not in shift_row and "randomly placed grid" in shift_row


def test_a_shortfall_is_said_so(tmp_path, make_line):
    path = tmp_path / "results.jsonl"
    lines = [make_line("pixel", GOALS[:k], subset_index=0) for k in (1, 2, 3)]
    lines.append(make_line("pixel", GOALS[:4], ALL, subset_index=0))
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    text = report.build_report(path, tmp_path / "fig", "fig/", "python -m experiments.report x")
    assert "**short of the paper** (4/9 vs 2/9)" in text
    shortfall = text.split("### Short of the paper")[1].split("###")[0]
    assert "| pixel | 2/9 | 4/9 | 1 | 22.2% | 1 of 1 |" in shortfall  # the k=2 subset r0c0,r0c1: one row
    assert (tmp_path / "fig" / "fig5_button2d.png").exists()


def test_table_1_compares_the_best_subset_and_names_an_informative_one_that_differs(tmp_path, make_line):
    path = tmp_path / "results.jsonl"
    informative = make_line("index", ["r0c0", "r0c2", "r2c0"], _partial(0.0), subset_index=None)
    lines = [make_line("index", ["r0c1", "r1c1", "r2c2"], ALL, env="button"), informative]
    informative["env"] = "button"
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    text = report.build_report(path, tmp_path / "fig", "fig/", "python -m experiments.report x")
    row = next(r for r in text.splitlines() if r.startswith("| index |") and "6/9 (Table 1)" in r)
    assert "best subset: better than the paper (3/9 vs 6/9)" in row
    assert "informative subset: not determined: only k ≤ 3 was run" in row


def test_no_shortfall_section_when_the_paper_is_matched(results, tmp_path):
    text = report.build_report(results, tmp_path / "fig", "fig/", "python -m experiments.report x")
    assert "### Short of the paper" not in text


def test_settings_are_kept_apart(tmp_path, make_line):
    lines = [make_line("index", ["r0c0"], steps=500), make_line("index", ["r0c0"], steps=1500)]
    lines[0]["run_id"] += "_a"
    variants = report.group_variants(lines)["button2d"]
    labels = sorted(v.label for v in variants)
    assert labels == ["index (1500 steps, 50 demos)", "index (500 steps, 50 demos)"]


def test_environments_come_in_the_papers_order_whatever_the_files_order(tmp_path, make_line):
    path = tmp_path / "results.jsonl"
    lines = [make_line("index", GOALS[:3], env=env) for env in ("peg", "button", "button2d")]
    path.write_text("".join(json.dumps(line) + "\n" for line in lines))
    text = report.build_report(path, tmp_path / "fig", "fig/", "python -m experiments.report x")
    headings = [h for h in text.splitlines() if h.startswith("## ")]
    assert headings == [
        "## 2D button grid (`button2d`)",
        "## 3D button panel (`button`)",
        "## peg insertion (`peg`)",
    ]


def test_peers_get_their_own_table_beside_paramskill_on_the_same_goals(results, tmp_path, make_line):
    informative = ["r0c0", "r0c2", "r2c0"]
    peers = tmp_path / "peers" / "results.jsonl"
    peers.parent.mkdir()
    act = make_line("act", informative, _partial(0.0), steps=4000, train_s=1600.0, batch_size=8)
    peers.write_text(json.dumps(act) + "\n")
    text = report.build_report([results, peers], tmp_path / "fig", "fig/", "python -m experiments.report x")
    table = text.split("## LeRobot's own policies on the same goals")[1]
    rows = [r for r in table.splitlines() if r.startswith("| ") and "r0c0,r0c2,r2c0" in r]
    assert rows == [
        "| ParamSkill (index tau) | 3 | r0c0,r0c2,r2c0 | 1500 x 32 | 3.3 min | 240 | 100% | 100% | 100% |",
        "| ACT | 3 | r0c0,r0c2,r2c0 | 4000 x 8 | 26.7 min | 20 | 66.7% | 100% | 88.9% |",
    ]
    assert "act" not in text.split("## LeRobot's own")[0].split("### Lowest number")[1]  # not a tau variant


def test_empty_results_are_an_error(tmp_path, capsys):
    (tmp_path / "results.jsonl").write_text("")
    assert report.main([str(tmp_path)]) == 2
    assert "no results" in capsys.readouterr().err
