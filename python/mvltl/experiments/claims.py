"""The claims of the paper's Sec. V, each with a verdict computed from the experiments' records.

Every experiment saves what it measured under ``--out`` (``results_<experiment>.json``;
the infeasibility study ``infeasibility/results.json``). ``claims(root)`` reads those records
and judges each claim of Sec. V by a stated rule: **holds**, **does not hold**, **not separated by
this budget** (a comparison in which no method succeeded), or **not run** when its experiment
has no record (yet). Nothing here trains or evaluates; ``mvltl experiment
all`` writes this section last, and ``mvltl experiment claims`` rewrites it from the records.
"""
from __future__ import annotations

import json
from pathlib import Path

from .report import load_result, machine_line, replace_section

__all__ = ["claims", "write_claims", "SECTION", "MINIMAL_SHARE", "EXACT_SHARE", "NOT_SEPARATED"]

SECTION = "Claims of Sec. V: verdicts"
#: "The chained policy minimally violates the task": its final success (no collision,
#: monitored violation = the plan's minimum) is at least this, in mean over seeds.
MINIMAL_SHARE = 0.8
#: "Feasible tasks are satisfied exactly": at least this share of the monitored episodes.
EXACT_SHARE = 0.9

_PAPER = {
    "car": "Fig. 4: on the car's φ1,inf (\"φ1,fin has the same comparison results\") D-RRT* performs better than "
           "TL, NED and G-RRT*",
    "drone": "Fig. 5: on the quadrotor's φ2,inf (and φ2,fin) D-RRT* performs better than TL, NED and G-RRT*",
}


#: The verdict of a comparison no method succeeded in: the budget tested nothing.
NOT_SEPARATED = "not separated by this budget"


def _verdict(ok: bool | None) -> str:
    return "not run" if ok is None else ("holds" if ok else "does not hold")


def _learning(rec: dict | None) -> list[dict]:
    out = []
    for robot in ("car", "drone"):
        claim = dict(claim=_PAPER[robot], experiment="learning-curves",
                     rule="D-RRT* beats every baseline on each of the robot's scenarios; " + (rec or {}).get(
                         "rule", "final success beyond the seeds' spread"))
        mine = [c for c in (rec or {}).get("claims", []) if c["scenario"].startswith(robot)]
        if not mine:
            out.append(dict(claim, verdict="not run", numbers="no learning-curve record for this robot"))
            continue
        nums = "; ".join(f"{c['scenario']} vs {c['baseline']}: {c['ours_final']:.2f} ± {c['ours_std']:.2f} vs "
                         f"{c['baseline_final']:.2f} ± {c['baseline_std']:.2f} ({c['verdict']})" for c in mine)
        # A tie at zero is not a loss: say when the budget let no method succeed at all.
        succeeded = {c["scenario"] for c in mine if c["ours_final"] > 0 or c["baseline_final"] > 0}
        idle = sorted({c["scenario"] for c in mine} - succeeded)
        if idle:
            nums += (f" — no method succeeded at the end on {', '.join(idle)}: this budget does not separate "
                     "the methods there")
        verdict = _verdict(all(c["holds"] for c in mine))
        # Lost only on scenarios where nothing succeeded: untested rather than refuted.
        if verdict != "holds" and all(c["holds"] or c["scenario"] in idle for c in mine):
            verdict = NOT_SEPARATED
        out.append(dict(claim, verdict=verdict, numbers=nums, budget=rec["budget"]))
    return out


def _sweep(rec: dict | None) -> list[dict]:
    """Fig. 4 / 5's comparison at the sweep's largest budget (``sweep.py``), per robot."""
    out = []
    for robot in ("car", "drone"):
        claim = dict(claim=_PAPER[robot] + ", at larger budgets", experiment="sweep",
                     rule="D-RRT* beats every baseline at the sweep's largest multiple of the budget (the learning "
                          "curves' rule); not separated when no two methods differ at any multiple")
        mine = {k: v for k, v in (rec or {}).get("summary", {}).items() if k.startswith(robot)}
        if not mine:
            out.append(dict(claim, verdict="not run", numbers="no sweep record for this robot"))
            continue
        top = str(rec["multiples"][-1])
        nums, ok, separated = [], True, False
        for scen, v in mine.items():
            separated |= v["separated_at"] is not None
            ok &= bool(v["verdicts"].get(top)) and all(x == "better" for x in v["verdicts"][top].values())
            cells = ", ".join(f"{m} " + " / ".join(f"{c['final_mean']:.2f}" for k, c in m_v["curve"].items()
                                                     if int(k) in rec["multiples"])
                              for m, m_v in v["methods"].items())
            nums.append(f"{scen} at {' / '.join(f'{k}x' for k in rec['multiples'])}: {cells}; "
                        + ("not separated" if v["separated_at"] is None else f"separated at {v['separated_at']}x"))
        verdict = "holds" if ok else ("does not hold" if separated else NOT_SEPARATED)
        out.append(dict(claim, verdict=verdict, numbers="; ".join(nums), budget=f"{rec['budget']} x {top}"))
    return out


def _minimal(rec: dict | None) -> dict:
    claim = dict(claim="The learned D-RRT* chained policy minimally violates the infeasible tasks (Problem 1, Theorem 2)",
                 experiment="learning-curves",
                 rule=f"final success of D-RRT* (no collision and monitored violation = the plan's minimum) ≥ "
                      f"{MINIMAL_SHARE:.0%} in mean over seeds on every learning scenario")
    mine = {k: v for k, v in (rec or {}).get("summary", {}).items() if k.endswith("/D-RRT*")}
    if not mine:
        return dict(claim, verdict="not run", numbers="no learning-curve record")
    nums = "; ".join(f"{k.split('/')[0]}: {v['final_mean']:.2f} ± {v['final_std']:.2f} (monitored violation "
                     f"{v['final_violation']}, plan minimum {v['plan_minimum']})" for k, v in mine.items())
    return dict(claim, verdict=_verdict(all(v["final_mean"] >= MINIMAL_SHARE for v in mine.values())), numbers=nums,
                budget=rec["budget"])


def _feasibility(rec: dict | None) -> dict:
    claim = dict(claim="Feasibility generalisation: with the sealing walls removed the framework satisfies the "
                       "feasible tasks exactly", experiment="feasibility",
                 rule=f"the plan's violation is 0 and ≥ {EXACT_SHARE:.0%} of the monitored episodes satisfy the task "
                      f"exactly (no collision, violation 0), on every feasibility scenario")
    recs = (rec or {}).get("records", [])
    if not recs:
        return dict(claim, verdict="not run", numbers="no feasibility record")
    ok = all(r["feasible_plan_violation"] == 0 and r["exact_rate"] >= EXACT_SHARE for r in recs)
    nums = "; ".join(f"{r['scenario']}: plan violation {r['sealed_plan_violation']} sealed → "
                     f"{r['feasible_plan_violation']} open, exactly satisfied {r['exact']}/{r['episodes']}" for r in recs)
    return dict(claim, verdict=_verdict(ok), numbers=nums, budget=rec["budget"])


def _infeasibility(rec: dict | None) -> dict:
    claim = dict(claim="Fig. 6a: on random worlds with 12 goals our framework always finds a minimally-violating "
                       "plan, while the feasible-only planner returns none where a goal is sealed",
                 experiment="infeasibility",
                 rule="relaxed planning finds a plan on every trial of φ3,fin and φ3,inf, and `relax=False` finds "
                      "none on the infeasible trials")
    if not rec or not rec.get("trials"):
        return dict(claim, verdict="not run", numbers="no infeasibility record")
    tasks = rec["config"]["tasks"]
    trials = rec["trials"]
    bad = [t for t in trials if not t["feasible"]]
    relaxed = {n: sum(t["plans"][f"{n}/relaxed"]["found"] for t in trials) for n in tasks}
    strict_bad = {n: sum(t["plans"][f"{n}/no_relax"]["found"] for t in bad) for n in tasks}
    ok = all(relaxed[n] == len(trials) for n in tasks) and all(v == 0 for v in strict_bad.values())
    nums = "; ".join(f"{n}: relaxed {relaxed[n]}/{len(trials)}, relax=False on the {len(bad)} infeasible trials "
                     f"{strict_bad[n]}/{len(bad)}" for n in tasks)
    return dict(claim, verdict=_verdict(ok), numbers=nums, budget=f"{len(trials)} trials")


def _accepting(rec: dict | None) -> dict:
    claim = dict(claim="Hasanbeig et al.'s accepting-sets approach returns no solution on φ1,fin with g2 sealed (its "
                       "only accepting set is inaccessible)", experiment="accepting-sets",
                 rule="the exact product has no plan and the accepting-sets reward is 0 on every episode of every "
                      "policy")
    if not rec:
        return dict(claim, verdict="not run", numbers="no accepting-sets record")
    ok = (not rec["strict_plan_found"]) and all(v["reward_max"] == 0 for v in rec["summary"].values())
    nums = (f"exact plan: {'found' if rec['strict_plan_found'] else 'none'}; minimum-violation plan: violation "
            f"{rec['plan_violation']}; " + "; ".join(f"{k}: reward max {v['reward_max']} over {v['episodes']} "
                                                     f"episodes, minimally violating {v['minimally_violating']}"
                                                     for k, v in rec["summary"].items()))
    return dict(claim, verdict=_verdict(ok), numbers=nums, budget=rec["budget"])


def _efficiency(rec: dict | None) -> dict:
    claim = dict(claim="Fig. 6b: D-RRT* trains each reach-avoid sub-task faster than D-NED (φ1,fin, φ2,fin, φ3,fin)",
                 experiment="efficiency", rule=(rec or {}).get("rule", "on every scenario: at least as many "
                                                 "segments reach 90 % with D-RRT* as with D-NED, and a lower median "
                                                 "wall time to 90 % among them"))
    cs = (rec or {}).get("claims", [])
    if not cs:
        return dict(claim, verdict="not run", numbers="no efficiency record")

    def w(x):
        return "-" if x is None else f"{x:.0f} s"

    nums = "; ".join(f"{c['scenario']}: {c['ours_reached']} vs {c['ned_reached']} of {c['segments']} segments at 90 %, "
                     f"median {w(c['ours_median_wall'])} vs {w(c['ned_median_wall'])}" for c in cs)
    return dict(claim, verdict=_verdict(all(c["holds"] for c in cs)), numbers=nums, budget=rec["budget"])


def claims(root: str | Path, infeasibility_dir: str | Path | None = None, suffix: str = "") -> list[dict]:
    """Every claim of Sec. V with its verdict, rule and numbers, from the records under ``root``
    (``suffix``: a protocol's ``file_suffix``; empty for the default protocol)."""
    root = Path(root)
    inf_dir = Path(infeasibility_dir) if infeasibility_dir is not None else root / "infeasibility"
    try:
        inf = json.loads((inf_dir / "results.json").read_text())
    except (OSError, json.JSONDecodeError):
        inf = None
    learning = load_result(root, f"learning_curves{suffix}")
    return (_learning(learning) + _sweep(load_result(root, f"sweep{suffix}")) + [_minimal(learning), _feasibility(load_result(root, f"feasibility{suffix}")),
                                   _infeasibility(inf), _accepting(load_result(root, f"accepting_sets{suffix}")),
                                   _efficiency(load_result(root, f"efficiency{suffix}"))])


def write_claims(results_md: str | Path, root: str | Path, command: str,
                 infeasibility_dir: str | Path | None = None, protocol=None) -> list[dict]:
    """Replace the claims section of ``results_md`` (of ``protocol``'s records; default: the
    paper's protocol); returns the claims."""
    suffix = "" if protocol is None else protocol.file_suffix
    cs = claims(root, infeasibility_dir, suffix)
    lines = [f"`{command}` (from the records under `{root}`; each experiment's own section below has its numbers, "
             f"command, date and wall time). " + machine_line(), "",
             "| claim (paper, Sec. V) | verdict | rule | numbers | experiment (budget) |", "|---|---|---|---|---|"]
    for c in cs:
        lines.append(f"| {c['claim']} | **{c['verdict']}** | {c['rule']} | {c['numbers']} | "
                     f"{c['experiment']} ({c.get('budget', '-')}) |")
    title = SECTION if protocol is None else protocol.section(SECTION)
    replace_section(results_md, title, "\n".join(lines), first=True)
    return cs
