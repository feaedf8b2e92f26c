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
from mvltl.experiments.ablation import SECTION as ABLATION  # noqa: E402
from mvltl.experiments.claims import NOT_SEPARATED  # noqa: E402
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
                                accepting=scen.name, ablation=scen.name, sweep=(scen.name,))
    kw = dict(root=d / "runs", results_md=d / "results.md", figures=d / "figures", workers=2, progress=False,
              scenarios={scen.name: scen})
    out = {"dir": d, "budget": budget}
    out["curves"] = experiments.learning_curves(budget, **kw)
    train_json = sorted((d / "runs").rglob("train.json"))
    out["mtimes"] = {p: p.stat().st_mtime_ns for p in train_json}
    out["feasibility"] = experiments.feasibility(budget, **kw)
    out["efficiency"] = experiments.efficiency(budget, **kw)
    out["accepting"] = experiments.accepting_sets(budget, **kw)
    out["ablation"] = experiments.ablation(budget, **kw)
    out["sweep"] = experiments.sweep(budget, **kw)
    out["scenarios"] = {scen.name: scen}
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


def test_learning_curves_count_each_methods_policies_by_their_own_evaluations(ran):
    """The report says how many policies of each method ever succeeded on their own: a chain's
    success of 0 is explained by the pieces that never did. Recounted from the pieces' files."""
    b, summary = ran["budget"], ran["curves"]["summary"]
    for method in experiments.METHODS:
        slug = method.lower().replace("*", "star").replace("-", "_")
        folders = sorted((ran["dir"] / "runs" / "car_tiny_fin" / "sealed" / slug / experiments.Protocol().tag).glob(
            f"steps{b.steps}_seed*"))          # (the sweep's runs are longer: other folders)
        results = [json.loads(f.read_text()) for d in folders for f in d.glob("*/result.json")]
        counts = summary[f"car_tiny_fin/{method}"]
        assert counts["policies_trained"] == len(results) > 0
        if method in ("G-RRT*", "TL"):
            assert counts["policies_trained"] == b.seeds            # one policy for the whole task per seed
        assert counts["policies_any"] == sum(r["best_success"] > 0 for r in results)
        assert counts["policies_90"] == sum(r["best_success"] >= 0.9 for r in results) <= counts["policies_any"]
    section = (ran["dir"] / "results.md").read_text()
    assert "any own evaluation > 0 / ≥ 90 %" in section


def test_snapshots_are_kept_at_every_point(ran):
    b = ran["budget"]
    every = b.steps // b.points
    run = ran["dir"] / "runs" / "car_tiny_fin" / "sealed" / "d_rrtstar" / experiments.Protocol().tag / f"steps{b.steps}_seed0"
    job = next(run.glob("segment_00*"))     # (the ablation's variants are other folders)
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
                    "Baseline: visiting accepting sets (Hasanbeig et al.)", ABLATION, "Budget sweep"):
        assert text.count(f"## {section}\n") == 1, section
    # every section states its measured wall time
    assert text.count("Wall time: ") == 6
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


def test_infeasibility_report_names_the_budget_it_ran_for(tmp_path):
    """The small and paper budgets run the same 50 trials: the section's command must be the one
    that made it (the paper run's section once said --budget small), read from the record."""
    r = experiments.infeasibility(trials=2, goals=4, out_dir=tmp_path, iterations=300, time_limit=0.3,
                                  progress=False, results_md=None, figure=None, budget="paper")
    assert r["config"]["budget"] == "paper"
    for name in ("paper", "small"):
        r["config"]["budget"] = name
        experiments.write_report(r, results_md=tmp_path / f"{name}.md", figure=None)
        assert f"mvltl experiment infeasibility --budget {name}`" in (tmp_path / f"{name}.md").read_text()
    del r["config"]["budget"]  # a record without it and with 2 trials: the tiny budget's count
    experiments.write_report(r, results_md=tmp_path / "old.md", figure=None)
    assert "mvltl experiment infeasibility --budget tiny`" in (tmp_path / "old.md").read_text()


def test_budget_rejects_unknown_names():
    with pytest.raises(ValueError, match="unknown budget"):
        experiments.budget("huge")


@pytest.mark.parametrize("name", ["infeasibility", "learning-curves", "feasibility", "efficiency", "accepting-sets",
                                  "ablation", "sweep", "all", "claims"])
def test_experiment_help(name):
    out = subprocess.run([sys.executable, "-m", "mvltl", "experiment", name, "--help"], capture_output=True,
                         text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert out.returncode == 0, out.stderr
    assert ("--out" if name == "claims" else "--budget") in out.stdout


def test_trajectory_figures_of_the_chained_policies(ran):
    (eps,) = ran["curves"]["trajectories"].values()
    assert [e["method"] for e in eps][0] == "D-RRT*" and len(eps) == 2      # and the best baseline
    for e in eps:
        assert Path(e["figure"]).stat().st_size > 10_000
        assert e["outcome"] in ("success", "collision", "violation above the plan's minimum")
    text = (ran["dir"] / "results.md").read_text()
    assert all(Path(e["figure"]).name in text for e in eps)


def test_ablation_compares_variants_at_equal_total_steps(ran):
    a = ran["ablation"]
    s = a["summary"]
    assert set(s) == {"tube", "ned", "tube_split", "ned_split", "tube_nbar", "tube_look", "ned_look"}
    totals = {k: v["policies"] * v["steps_per_policy"] for k, v in s.items()}
    # equal up to rounding: steps per policy T // pieces, snapshots every (steps // points) steps
    assert max(totals.values()) - min(totals.values()) <= max(v["policies"] for v in s.values()) * ran["budget"].points, totals
    assert {x["verdict"] for x in a["answers"]} <= {"better", "worse", "tie"} and len(a["answers"]) == 8
    for v in s.values():        # every seed's policies counted by their own evaluations
        assert v["policies_trained"] == v["policies"] * ran["budget"].seeds
        assert 0 <= v["policies_90"] <= v["policies_any"] <= v["policies_trained"]
    assert a["reading"] and Path(a["figure"]).stat().st_size > 10_000
    # the paper-protocol variants are the learning curves' runs: trained once
    assert s["tube"]["steps_per_policy"] == ran["budget"].steps


def test_schedule_counts_every_step_once_and_finished_runs_as_done(ran):
    from mvltl.experiments.schedule import make_schedule

    root = ran["dir"] / "runs"
    sections = [(n, e.runs(ran["budget"], ran["scenarios"], experiments.Protocol(), root))
                for n, e in experiments.EXPERIMENTS.items()]
    sched = make_schedule(sections, root)
    shared = [e for e in sched.entries if e.shared_with]
    assert {e.section for e in shared} >= {"ablation", "efficiency", "accepting-sets"}
    folders = [e.run.folder(root) for e in sched.own()]
    assert len(folders) == len(set(folders))
    assert sched.total() == sum(e.steps for e in sched.own()) > 0
    # everything has been trained by the fixture: a rerun trains nothing
    assert sched.done() == sched.total()
    assert all(e.cached for e in sched.own())


def test_claims_have_verdicts_from_the_records(ran, tmp_path):
    experiments.infeasibility(trials=2, goals=4, out_dir=tmp_path / "inf", iterations=500, time_limit=0.5,
                              progress=False, results_md=None, figure=None)
    md = tmp_path / "r.md"
    md.write_text("# Results\n\n## Other\n\nx\n")
    cs = experiments.write_claims(md, ran["dir"] / "runs", "mvltl experiment claims", infeasibility_dir=tmp_path / "inf")
    assert len(cs) == 9 and all(c["verdict"] in ("holds", "does not hold", "not run", NOT_SEPARATED) for c in cs)
    by = {c["experiment"]: c for c in cs}
    assert by["accepting-sets"]["verdict"] == "holds"        # the sealed world has no exact plan
    assert by["infeasibility"]["verdict"] == "holds"
    assert [c["verdict"] for c in cs if c["claim"].startswith("Fig. 5")] == ["not run"] * 2   # no quadrotor here
    (car_sweep,) = [c for c in cs if c["experiment"] == "sweep" and c["claim"].startswith("Fig. 4")]
    assert car_sweep["verdict"] != "not run" and "car_tiny_fin at 1x / 2x" in car_sweep["numbers"]
    text = md.read_text()
    assert text.index("## Claims of Sec. V") < text.index("## Other")


def test_learning_claim_says_when_no_method_succeeded():
    from mvltl.experiments.claims import _learning

    def c(scen, base, ours, theirs):
        return dict(scenario=scen, baseline=base, holds=False, verdict="tie", ours_final=ours, ours_std=0.0,
                    baseline_final=theirs, baseline_std=0.0)

    rec = dict(budget="paper", claims=[c("car_phi1_fin", "NED", 0.0, 0.0), c("car_phi1_fin", "TL", 0.0, 0.0),
                                       c("car_phi1_inf", "NED", 0.0, 0.4)])
    car = _learning(rec)[0]
    assert car["verdict"] == "does not hold"
    assert "no method succeeded at the end on car_phi1_fin:" in car["numbers"]
    assert "car_phi1_inf:" not in car["numbers"].split("—")[1]   # NED succeeded there


def test_learning_claim_is_not_separated_when_nothing_succeeded_anywhere():
    from mvltl.experiments.claims import _learning

    tie = dict(holds=False, verdict="tie", ours_final=0.0, ours_std=0.0, baseline_final=0.0, baseline_std=0.0)
    rec = dict(budget="paper", claims=[dict(tie, scenario="car_phi1_fin", baseline="NED"),
                                       dict(tie, scenario="car_phi1_inf", baseline="TL")])
    assert _learning(rec)[0]["verdict"] == NOT_SEPARATED


def test_sweep_reports_every_multiple_at_equal_steps(ran):
    b, sw = ran["budget"], ran["sweep"]
    rows = sw["rows"]
    assert len(rows) == len(experiments.METHODS) * b.seeds * b.sweep_multiples[-1]
    for k in b.sweep_multiples:          # every method at the same total steps at every multiple
        totals = {r["total_steps"] for r in rows if r["multiple"] == k}
        assert len(totals) == 1
        per_piece = [r for r in rows if r["multiple"] == k and r["method"] == "D-RRT*"]
        assert per_piece[0]["steps_per_policy"] == k * b.steps
    summary = sw["summary"]["car_tiny_fin"]
    assert set(summary["methods"]) == set(experiments.METHODS)
    for m in summary["methods"].values():
        assert set(m["curve"]) == {str(k) for k in b.sweep_multiples}
    assert set(summary["verdicts"]) == {str(k) for k in b.sweep_multiples}
    assert Path(sw["figures"]["car_tiny_fin"]).stat().st_size > 10_000
    text = (ran["dir"] / "results.md").read_text()
    assert text.count("## Budget sweep\n") == 1 and "success at 2x" in text
    # one run per seed to the largest multiple, a snapshot at every multiple
    run = ran["dir"] / "runs" / "car_tiny_fin" / "sealed" / "ned" / experiments.Protocol().tag / f"steps{2 * b.steps}_seed0"
    job = next(run.glob("segment_00*"))
    snaps = sorted(int(p.stem.split("_")[1]) for p in (job / "snapshots").glob("model_*.zip"))
    assert snaps and snaps == [b.steps * k for k in range(1, len(snaps) + 1)]


def test_sweep_summary_says_where_the_methods_separate():
    from mvltl.experiments.claims import _sweep
    from mvltl.experiments.sweep import summarize

    success = {("D-RRT*", 1): [0, 0, 0], ("D-RRT*", 2): [0.9, 0.8, 1.0], ("D-RRT*", 3): [1, 1, 1],
               ("NED", 1): [0, 0, 0], ("NED", 2): [0, 0, 0], ("NED", 3): [0, 0.1, 0]}
    rows = [dict(scenario="car_phi1_fin", method=m, seed=i, multiple=k, success_rate=v)
            for (m, k), vals in success.items() for i, v in enumerate(vals)]
    s = summarize(rows, (1, 3))["car_phi1_fin"]
    assert s["methods"]["D-RRT*"]["left_zero_at"] == 2 and s["methods"]["NED"]["left_zero_at"] == 3
    assert s["verdicts"] == {"1": {"NED": "tie"}, "3": {"NED": "better"}}
    assert s["separated_at"] == 3                 # the reported multiples only
    rec = dict(budget="paper", multiples=[1, 3], summary={"car_phi1_fin": s})
    car, drone = _sweep(rec)
    assert car["verdict"] == "holds" and drone["verdict"] == "not run"
    flat = [dict(r, success_rate=0.0) for r in rows]
    rec["summary"] = {"car_phi1_fin": summarize(flat, (1, 3))["car_phi1_fin"]}
    assert _sweep(rec)[0]["verdict"] == NOT_SEPARATED


def test_protocol_dynamics_reach_every_job_and_name_the_runs(tmp_path):
    """``--dynamics perturbed``: every method trains and is evaluated in the robot's perturbed
    preset; the runs live in their own folders; the nominal protocol's configs are unchanged."""
    with pytest.raises(ValueError, match="dynamics must be one of"):
        experiments.Protocol(dynamics="windy")
    p = experiments.protocol("product", dynamics="perturbed")
    assert p.tag == "split0_look2_nbar-nominal_product_perturbed"
    assert p.cli_args() == "--protocol product --dynamics perturbed"
    assert "perturbed dynamics" in p.describe()
    (tmp_path / "sealed.json").write_text(json.dumps(_world(RING)))
    scen = Scenario("car_tiny_fin", "car, tiny φ1,fin", "car", str(tmp_path / "sealed.json"),
                    str(tmp_path / "sealed.json"), PHI1_FIN)
    budget = experiments.budget("tiny", learning=(scen.name,), methods=("D-RRT*",))
    run = experiments.Run.for_budget(scen, "sealed", "D-RRT*", 0, budget, p)
    assert run.config(1).dynamics == "perturbed" and run.config(1).residual
    nominal = experiments.Run.for_budget(scen, "sealed", "D-RRT*", 0, budget, experiments.protocol("product"))
    assert nominal.config(1).dynamics is None
    out = experiments.learning_curves(budget, root=tmp_path / "runs", results_md=tmp_path / "r.md",
                                      figures=tmp_path / "f", workers=1, progress=False,
                                      scenarios={scen.name: scen}, protocol=p)
    from mvltl.training.manifest import read_manifest

    manifest = read_manifest(run.folder(tmp_path / "runs"))
    assert {e["job"]["config"]["dynamics"] for e in manifest["jobs"]} == {"perturbed"}
    assert out["protocol"] == p.tag and "## Learning curves (Fig. 4, 5) [" + p.tag + "]" in (tmp_path / "r.md").read_text()


def test_overall_progress_reads_the_pieces_files(tmp_path):
    from mvltl.experiments.progress import Overall
    from mvltl.experiments.schedule import Entry, Schedule

    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    sched = Schedule(tmp_path, [Entry("s", None, [(str(a), 100), (str(b), 50)], cached=False)])
    (a / "checkpoint.json").write_text(json.dumps({"steps": 40}))   # kept by an interrupted run
    (a / "progress.json").write_text(json.dumps({"steps": 45}))     # lost: after its last checkpoint
    with Overall(sched, show=False, poll_s=0.05) as o:
        assert o.done_before == 40 and o.total == 150 and o.poll() == 40
        (a / "progress.json").write_text(json.dumps({"steps": 70}))
        (b / "result.json").write_text(json.dumps({"status": "ok", "steps": 20}))   # an early stop: done
        with o.training():
            pass
        assert o.done == 120 and o.trained == 80 and o.train_wall_s >= 0
        (b / "result.json").unlink()          # a resumed piece rewrites its result: never counts back
        assert o.poll() == 120


def test_interrupted_experiment_resumes_from_its_cache(tmp_path):
    """Kill a tiny learning-curves run mid-training (D-RRT*'s pieces finished, NED's training:
    one worker trains one group after the other); the rerun takes the finished pieces from
    their final checkpoints and trains only what was left."""
    import signal
    import time

    from mvltl.experiments.curves import runs_for
    from mvltl.experiments.schedule import job_done, make_schedule

    (tmp_path / "sealed.json").write_text(json.dumps(_world(RING)))
    scen = Scenario("car_tiny_fin", "car, tiny φ1,fin", "car", str(tmp_path / "sealed.json"),
                    str(tmp_path / "sealed.json"), PHI1_FIN)
    budget = experiments.budget("tiny", learning=(scen.name,), methods=("D-RRT*", "NED"), steps=600)
    root = tmp_path / "runs"
    script = (f"import json; from mvltl import experiments; from mvltl.experiments.scenarios import Scenario\n"
              f"scen = Scenario(*json.loads({json.dumps(json.dumps([scen.name, scen.title, 'car', scen.spec, scen.spec, PHI1_FIN]))}))\n"
              f"b = experiments.budget('tiny', learning=(scen.name,), methods=('D-RRT*', 'NED'), steps=600)\n"
              f"experiments.learning_curves(b, root={str(root)!r}, results_md=None, figures={str(tmp_path / 'f')!r}, "
              f"workers=1, progress=False, scenarios={{scen.name: scen}})\n")
    sched = make_schedule([("learning-curves", runs_for(budget, {scen.name: scen}, experiments.Protocol(), root))], root)

    def finished():
        return [e for e in sched.own() if all(job_done(d, n) == n for d, n in e.jobs)]

    proc = subprocess.Popen([sys.executable, "-c", script], start_new_session=True,
                            env=dict(os.environ, OMP_NUM_THREADS="1"))
    try:
        deadline = time.monotonic() + 240
        while time.monotonic() < deadline and proc.poll() is None:
            if 0 < len(finished()) < len(sched.own()):     # one run's pieces done, the other's training
                break
            time.sleep(0.5)
        assert proc.poll() is None, "the run ended before it could be interrupted"
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)      # the whole group: the spawned workers too
        proc.wait()
    done_before = sched.done()
    assert 0 < done_before < sched.total()
    assert all(e.run.manifest(root) is None for e in sched.own())
    (done_run,) = finished()
    out = experiments.learning_curves(budget, root=root, results_md=None, figures=tmp_path / "f", workers=1,
                                      progress=False, scenarios={scen.name: scen})
    # the finished run's pieces were taken from their final checkpoints, not trained again
    assert all(r.get("resumed_from") for r in done_run.run.manifest(root)["results"])
    assert out["timing"]["cached_steps"] == done_before
    assert out["timing"]["trained_steps"] == sched.total() - done_before


def test_dry_run_lists_the_runs_and_the_total(tmp_path):
    out = subprocess.run([sys.executable, "-m", "mvltl", "experiment", "all", "--budget", "tiny", "--dry-run",
                          "--out", str(tmp_path), "--rate", "100"], capture_output=True, text=True,
                         env=dict(os.environ, OMP_NUM_THREADS="1"))
    assert out.returncode == 0, out.stderr
    assert "| learning-curves | car_phi1_fin | sealed | D-RRT* |" in out.stdout
    assert "(shared with learning-curves)" in out.stdout
    assert "estimated training wall time" in out.stdout and "--rate on the command line" in out.stdout
    assert not list(tmp_path.rglob("train.json"))           # nothing trained


def test_experiment_all_reports_the_wall_time_per_section_and_in_all(tmp_path, monkeypatch, capsys):
    """The orchestration of `mvltl experiment all` (the experiments replaced by stubs that train
    nothing): the total first, all.json, the run section and the claims section in results.md."""
    from mvltl import cli

    class Stub(experiments.Experiment):
        def __init__(self, real):
            self.name, self.help, self.in_all = real.name, real.help, real.in_all

        def run(self, budget, *, root, results_md, figures, workers, progress, protocol, overall):
            return dict(timing=dict(wall_s=1.5, steps=0, trained_steps=0, cached_steps=0))

    monkeypatch.setattr(experiments, "EXPERIMENTS", {n: Stub(e) for n, e in experiments.EXPERIMENTS.items()})
    md = tmp_path / "results.md"
    args = cli.build_parser().parse_args(["experiment", "all", "--budget", "tiny", "--out", str(tmp_path / "out"),
                                          "--results-md", str(md), "--figures", str(tmp_path / "fig"), "--quiet"])
    assert args.func(args) == 0
    out = capsys.readouterr().out
    assert "environment steps in all" in out.splitlines()[0] and "all experiments: " in out
    record = json.loads((tmp_path / "out" / "all.json").read_text())
    assert [s["section"] for s in record["sections"]] == [
        "learning-curves", "ablation", "feasibility", "efficiency", "accepting-sets", "infeasibility"]   # no sweep
    assert record["wall_s"] > 0
    text = md.read_text()
    assert text.index("## Run of `mvltl experiment all`") < text.index("## Claims of Sec. V") < text.index(
        "## Infeasibility study")
    assert "Wall time in all: **" in text
