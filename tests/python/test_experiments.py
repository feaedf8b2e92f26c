"""The paper's experiments (mvltl.experiments) at the ``tiny`` budget on a small world: each runs
end to end, writes its records, figure and report section, and the numbers are consistent
(equal steps across methods, the sealed world's exact planner finds nothing, the accepting-sets
reward is zero there, the feasible variant plans with violation 0). Seconds of training: the
measurements themselves are `mvltl experiment ... --budget small|paper` (docs/results.md)."""
from __future__ import annotations

import csv
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("stable_baselines3")
pytest.importorskip("pybullet")

from mvltl import experiments  # noqa: E402
from mvltl.experiments import report  # noqa: E402
from mvltl.experiments.scenarios import PHI1_FIN, Scenario  # noqa: E402

RING = [  # walls around g2 (the sealed variant)
    {"type": "box", "min": [2.6, 2.6], "max": [3.7, 2.72]},
    {"type": "box", "min": [2.6, 3.58], "max": [3.7, 3.7]},
    {"type": "box", "min": [2.6, 2.72], "max": [2.72, 3.58]},
    {"type": "box", "min": [3.58, 2.72], "max": [3.7, 3.58]},
]


def _world(obstacles):
    return {
        "dimension": 2, "bounds": [[0, 4], [0, 4]], "robot": {"radius": 0.15}, "start": [0.6, 0.6],
        "start_label": {"name": "ginit", "radius": 0.3}, "obstacle_label": "o",
        "obstacles": [{"type": "sphere", "center": [2.0, 1.8], "radius": 0.3}] + obstacles,
        "regions": {"g1": {"type": "sphere", "center": [0.8, 3.2], "radius": 0.4},
                    "g2": {"type": "box", "min": [2.9, 2.9], "max": [3.4, 3.4]},
                    "g3": {"type": "box", "min": [3.0, 0.5], "max": [3.6, 1.1]}},
        "task": PHI1_FIN, "planner": {"step": 0.4, "iterations": 2000, "seed": 0},
    }


@pytest.fixture(scope="module")
def ran(tmp_path_factory):
    """Every learning experiment once at the tiny budget, in one temporary folder."""
    d = tmp_path_factory.mktemp("experiments")
    (d / "sealed.json").write_text(json.dumps(_world(RING)))
    (d / "open.json").write_text(json.dumps(_world([])))
    scen = Scenario("car_tiny_fin", "car, tiny φ1,fin", "car", str(d / "sealed.json"), str(d / "open.json"), PHI1_FIN)
    budget = experiments.budget("tiny", learning=(scen.name,), feasibility=(scen.name,), efficiency=(scen.name,),
                                accepting=scen.name)
    kw = dict(root=d / "runs", results_md=d / "results.md", figures=d / "figures", workers=2, progress=False,
              scenarios={scen.name: scen})
    out = {"dir": d, "budget": budget}
    out["curves"] = experiments.learning_curves(budget, **kw)
    train_json = sorted((d / "runs").rglob("train.json"))
    out["mtimes"] = {p: p.stat().st_mtime_ns for p in train_json}
    out["feasibility"] = experiments.feasibility(budget, **kw)
    out["efficiency"] = experiments.efficiency(budget, **kw)
    out["accepting"] = experiments.accepting_sets(budget, **kw)
    return out


def test_learning_curves_compare_methods_at_equal_steps(ran):
    with (ran["dir"] / "runs" / "learning_curves.csv").open() as f:
        rows = list(csv.DictReader(f))
    b = ran["budget"]
    assert len(rows) == len(experiments.METHODS) * b.seeds * b.points
    by_point: dict[str, set] = {}
    for r in rows:
        by_point.setdefault(r["point"], set()).add(int(r["total_steps"]))
        assert 0.0 <= float(r["success_rate"]) <= 1.0
    assert all(len(s) == 1 for s in by_point.values()), f"methods at unequal steps: {by_point}"
    per_piece = [r for r in rows if r["method"] == "D-RRT*" and r["point"] == str(b.points)]
    assert int(per_piece[0]["steps_per_policy"]) == b.steps
    assert {c["baseline"] for c in ran["curves"]["claims"]} == {"G-RRT*", "NED", "TL"}
    assert Path(ran["curves"]["figures"]["car_tiny_fin"]).stat().st_size > 10_000


def test_snapshots_are_kept_at_every_point(ran):
    b = ran["budget"]
    every = b.steps // b.points
    job = next((ran["dir"] / "runs" / "car_tiny_fin" / "sealed" / "d_rrtstar").glob("*/*/segment_00*"))
    snaps = sorted(int(p.stem.split("_")[1]) for p in (job / "snapshots").glob("model_*.zip"))
    # one per evaluation point, from the first on; fewer only when the policy stopped early
    assert snaps and snaps == [every * k for k in range(1, len(snaps) + 1)] and snaps[-1] <= b.steps


def test_runs_are_shared_not_retrained(ran):
    # efficiency and accepting-sets reuse the learning-curve runs: their train.json is untouched
    for p, t in ran["mtimes"].items():
        assert p.stat().st_mtime_ns == t, f"{p} was rewritten"
    assert all(r["steps"] == ran["budget"].steps for r in ran["efficiency"]["records"])


def test_feasibility_plans_without_violation(ran):
    (rec,) = ran["feasibility"]["records"]
    assert rec["sealed_plan_violation"] >= 1
    assert rec["feasible_plan_violation"] == 0
    assert 0 <= rec["exact"] <= rec["episodes"]
    assert Path(ran["feasibility"]["figures"]["car_tiny_fin"]).exists()


def test_accepting_sets_reward_is_flat_when_sealed(ran):
    a = ran["accepting"]
    assert a["strict_plan_found"] is False
    assert len(a["automaton"]["accepting"]) >= 1
    for v in a["summary"].values():
        assert v["reward_max"] == 0
    assert a["plan_violation"] >= 1


def test_report_has_every_section_once(ran):
    text = (ran["dir"] / "results.md").read_text()
    for section in ("Learning curves (Fig. 4, 5)", "Feasibility generalisation", "Training efficiency (Fig. 6b)",
                    "Baseline: visiting accepting sets (Hasanbeig et al.)"):
        assert text.count(f"## {section}\n") == 1, section
    for link in [l for l in text.splitlines() if l.startswith("![")]:
        target = link[link.index("(") + 1:-1]
        assert (ran["dir"] / target).exists(), target


def test_exact_accepting_visits_on_scripted_words():
    import mvltl

    nba = mvltl.translate(PHI1_FIN)
    word = [set(), {"g1"}, set(), {"g2"}, {"g3"}, set(), {"ginit"}, set()]
    assert experiments.exact_accepting_visits(nba, [frozenset(w) for w in word]) == 1
    skipped = [w for w in word if w != {"g2"}]
    assert experiments.exact_accepting_visits(nba, [frozenset(w) for w in skipped]) == 0
    assert experiments.exact_accepting_visits(nba, [frozenset({"o"}), *map(frozenset, word)]) == 0


def test_replace_section_keeps_the_others(tmp_path):
    md = tmp_path / "r.md"
    report.replace_section(md, "A", "first")
    report.replace_section(md, "B", "second")
    report.replace_section(md, "A", "again")
    text = md.read_text()
    assert text.count("## A\n") == 1 and "again" in text and "first" not in text and "second" in text
    assert text.index("## A") < text.index("## B")


def test_infeasibility_tiny(tmp_path):
    r = experiments.infeasibility(trials=2, goals=4, out_dir=tmp_path, iterations=500, time_limit=0.5,
                                  progress=False, results_md=tmp_path / "r.md", figure=tmp_path / "f.png")
    assert len(r["trials"]) == 2 and (tmp_path / "f.png").exists()
    assert all(r["summary"][f"{t}/relaxed"]["success"] == 1.0 for t in r["config"]["tasks"])
    # The planner's certificate agrees with the study's independent flood fill, in both modes.
    assert all(r["summary"][f"{t}/{m}"]["certificate_agrees"] == 1.0
               for t in r["config"]["tasks"] for m in ("relaxed", "no_relax"))


def test_budget_rejects_unknown_names():
    with pytest.raises(ValueError, match="unknown budget"):
        experiments.budget("huge")


@pytest.mark.parametrize("name", ["infeasibility", "learning-curves", "feasibility", "efficiency", "accepting-sets", "all"])
def test_experiment_help(name):
    out = subprocess.run([sys.executable, "-m", "mvltl", "experiment", name, "--help"], capture_output=True,
                         text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert out.returncode == 0, out.stderr
    assert "--budget" in out.stdout
