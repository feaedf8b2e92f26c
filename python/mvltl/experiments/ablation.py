"""The ablation: which of our choices explains the learning-curve outcome.

On one scenario (``budget.ablation``, car φ1,fin by default) the tube reward (D-RRT*) and NED are
trained under the paper's protocol and with one factor changed at a time:

* splitting the segments into pieces of about 2.5 m (tube and NED),
* Theorem 1's n̄ = the env's step limit instead of the nominal steps (tube only: NED has no n̄),
* lookahead 2 (the targets of the reward in the observation; ``mvltl train``'s default) instead
  of the paper's bare observation (tube and NED).

Every variant gets the same total environment steps: ``budget.steps`` x (the pieces of the plan
without a split), dealt equally over its own pieces, so a split variant trains each of its more
pieces for fewer steps (the rule the learning curves use for the whole-task methods). The
no-split variants are the learning curves' own runs (same folders, trained once). Each variant
is evaluated like the learning curves (``runs.evaluate_snapshots``: the chained policy at
``points`` steps, monitored) and compared with ``curves.compare`` (final success beyond the
seeds' spread); the report's verdict sentences are generated from those comparisons.
"""
from __future__ import annotations

import csv
import io
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .base import Experiment
from .curves import RULE, compare
from .report import save_result, section_header, timing, write_section
from .runs import Run, evaluate_snapshots, own_evaluation_counts, plan_world
from .scenarios import Budget, Protocol, Scenario, scenarios_for
from .schedule import train_counted

__all__ = ["ablation", "runs_for", "VARIANTS", "SECTION"]

SECTION = "Ablation: tube vs NED, splitting, n̄, lookahead"
SPLIT = 2.5
LOOKAHEAD = 2


@dataclass(frozen=True)
class Variant:
    key: str
    label: str
    method: str
    protocol: Protocol


VARIANTS = (
    Variant("tube", "D-RRT* (tube), paper protocol", "D-RRT*", Protocol()),
    Variant("ned", "NED, paper protocol", "NED", Protocol()),
    Variant("tube_split", f"D-RRT*, split {SPLIT:g} m", "D-RRT*", Protocol(split_length=SPLIT)),
    Variant("ned_split", f"NED, split {SPLIT:g} m", "NED", Protocol(split_length=SPLIT)),
    Variant("tube_nbar", "D-RRT*, n̄ = step limit", "D-RRT*", Protocol(n_bar="step-limit")),
    Variant("tube_look", f"D-RRT*, lookahead {LOOKAHEAD}", "D-RRT*", Protocol(lookahead=LOOKAHEAD)),
    Variant("ned_look", f"NED, lookahead {LOOKAHEAD}", "NED", Protocol(lookahead=LOOKAHEAD)),
)

#: (comparison, variant a, variant b): the questions the report answers, a against b.
QUESTIONS = (
    ("tube vs NED, no split", "tube", "ned"),
    (f"tube vs NED, split {SPLIT:g} m", "tube_split", "ned_split"),
    (f"tube vs NED, lookahead {LOOKAHEAD}", "tube_look", "ned_look"),
    ("splitting, tube (split vs none)", "tube_split", "tube"),
    ("splitting, NED (split vs none)", "ned_split", "ned"),
    ("n̄, tube (nominal vs step limit)", "tube", "tube_nbar"),
    (f"lookahead, tube ({LOOKAHEAD} vs 0)", "tube_look", "tube"),
    (f"lookahead, NED ({LOOKAHEAD} vs 0)", "ned_look", "ned"),
)


def _pieces(scen: Scenario, root: Path, split: float) -> int:
    from mvltl.pieces import chain_pieces

    return len(chain_pieces(plan_world(scen, "sealed", root), split))


def _run(v: Variant, scen: Scenario, seed: int, budget: Budget, root: Path) -> Run:
    total = budget.steps * _pieces(scen, root, 0.0)
    steps = max(1, total // _pieces(scen, root, v.protocol.split_length))
    return Run(scen, "sealed", v.method, seed, steps, budget.points, budget.eval_episodes, budget.learning_starts,
               protocol=v.protocol)


def runs_for(budget: Budget, scenarios: dict[str, Scenario], protocol: Protocol | None = None,
             root: Path | None = None) -> list[Run]:
    """Every variant x seed on ``budget.ablation`` (``protocol`` is not used: the variants are
    the protocols)."""
    scen = scenarios[budget.ablation]
    return [_run(v, scen, seed, budget, Path(root)) for v in VARIANTS for seed in range(budget.seeds)]


def _summary(points: list[list[dict]]) -> dict:
    final = [p[-1]["success_rate"] for p in points]
    every = [[p[k]["success_rate"] for p in points] for k in range(min(len(p) for p in points))]
    return dict(final_mean=float(np.mean(final)), final_std=float(np.std(final)), seeds=len(final),
                auc=float(np.mean([x for col in every for x in col])),
                by_point=[float(np.mean(col)) for col in every],
                total_steps=[int(points[0][k]["total_steps"]) for k in range(len(every))])


def ablation(budget: Budget, root: str | Path = "out/experiments", results_md: str | Path | None = "docs/results.md",
             figures: str | Path = "docs/figures", workers: int = 2, progress: bool = True,
             scenarios: dict[str, Scenario] | None = None, protocol: Protocol | None = None, overall=None) -> dict:
    """Train (or reuse) every variant, evaluate, write ``<root>/ablation.csv``, the figure and
    the report section; returns the summary, the comparisons and the timing."""
    from mvltl.atomic import atomic_write_text

    t0 = time.monotonic()
    root, figures = Path(root), Path(figures)
    scenarios = scenarios or scenarios_for(budget.world)
    scen = scenarios[budget.ablation]
    runs = runs_for(budget, scenarios, None, root)
    _, total, before = train_counted(runs, root, workers, progress, overall)
    curves = evaluate_snapshots(runs, root, budget.episodes, workers=workers, progress=progress)
    by_variant: dict[str, list] = {v.key: [] for v in VARIANTS}
    rows = []
    for run, pts in zip(runs, curves):
        v = next(v for v in VARIANTS if v.method == run.method and v.protocol == run.protocol)
        by_variant[v.key].append(pts)
        rows += [dict(variant=v.key, method=run.method, protocol=run.protocol.tag, seed=run.seed,
                      steps_per_policy=p["steps_per_policy"], total_steps=p["total_steps"],
                      success_rate=p["success_rate"], mean_violation=p["mean_violation"], collisions=p["collisions"])
                 for p in pts]
    variant_of = {(v.method, v.protocol): v.key for v in VARIANTS}
    counts = own_evaluation_counts(runs, root, lambda r: variant_of[(r.method, r.protocol)])
    summary = {k: dict(_summary(pts), **counts.get(k, {}), label=next(v.label for v in VARIANTS if v.key == k),
                       policies=_pieces(scen, root, next(v.protocol.split_length for v in VARIANTS if v.key == k)),
                       steps_per_policy=int(pts[0][-1]["steps_per_policy"]) if pts[0] else None)
               for k, pts in by_variant.items()}
    answers = [dict(question=q, a=a, b=b, verdict=compare(summary[a], summary[b])) for q, a, b in QUESTIONS]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
    csv_path = atomic_write_text(root / "ablation.csv", buf.getvalue())
    fig = figures / "ablation.png"
    _plot(summary, by_variant, scen.title, fig)
    result = dict(budget=budget.name, scenario=scen.name, section=SECTION, summary=summary, answers=answers,
                  reading=_reading(answers), rule=RULE, csv=str(csv_path), figure=str(fig),
                  timing=timing(t0, total, before))
    save_result(root, "ablation", result)
    if results_md is not None:
        _report(result, budget, scen, Path(results_md), fig)
    return result


def _plot(summary: dict, by_variant: dict, title: str, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from mvltl.plotting import save_figure

    styles = {"": "-", "split": "--", "nbar": ":", "look": "-."}
    fig, axes = plt.subplots(1, 2, figsize=(11, 3.8), sharey=True)
    for ax, method, colour in ((axes[0], "D-RRT*", "#1f77b4"), (axes[1], "NED", "#2ca02c")):
        for v in VARIANTS:
            if v.method != method:
                continue
            pts = by_variant[v.key]
            n = min(len(p) for p in pts)
            xs = [pts[0][k]["total_steps"] for k in range(n)]
            vals = np.array([[p[k]["success_rate"] for k in range(n)] for p in pts])
            m, sd = vals.mean(axis=0), vals.std(axis=0)
            ls = styles[v.key.split("_")[1] if "_" in v.key else ""]
            ax.plot(xs, m, ls, marker="o", ms=3, color=colour, label=f"{v.label}: {summary[v.key]['final_mean']:.2f}")
            ax.fill_between(xs, m - sd, m + sd, color=colour, alpha=0.12, lw=0)
        ax.set_xlabel("environment steps (all policies of the variant)")
        ax.set_title(f"{title}: {method} variants (mean ± std over seeds)", fontsize=9)
        ax.legend(fontsize=7, title="variant: final success", title_fontsize=7)
    axes[0].set_ylabel("task success rate (monitored)")
    axes[0].set_ylim(-0.05, 1.05)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)


_WORDS = {"better": "better than", "worse": "worse than", "tie": "not distinguishable from"}
_EFFECT = {"better": "helps", "worse": "hurts", "tie": "does not measurably change"}


def _reading(answers: list[dict]) -> list[str]:
    """Sentences that explain the outcome, generated from the comparisons."""
    v = {x["a"] + "/" + x["b"]: x["verdict"] for x in answers}
    out = []
    plain, split, look = v["tube/ned"], v["tube_split/ned_split"], v["tube_look/ned_look"]
    if plain == split == look:
        out.append(f"Tube vs NED does not change with the protocol: the tube is {_WORDS[plain]} NED without a split, "
                   f"with a split and with lookahead alike, so neither splitting nor lookahead explains the "
                   f"learning-curve outcome of D-RRT* against NED.")
    else:
        out.append(f"Tube vs NED depends on the protocol: the tube is {_WORDS[plain]} NED without a split, "
                   f"{_WORDS[split]} it with a {SPLIT:g} m split and {_WORDS[look]} it with lookahead {LOOKAHEAD}; "
                   f"the protocol, not only the reward, decides that comparison.")
    out.append(f"Splitting {_EFFECT[v['tube_split/tube']]} the tube and {_EFFECT[v['ned_split/ned']]} NED "
               f"(at equal total steps).")
    out.append(f"n̄: the nominal steps (the paper's choice) are {_WORDS[v['tube/tube_nbar']]} the env's step limit "
               f"for the tube.")
    out.append(f"Lookahead {LOOKAHEAD} {_EFFECT[v['tube_look/tube']]} the tube and {_EFFECT[v['ned_look/ned']]} NED.")
    return out


def _report(result: dict, budget: Budget, scen: Scenario, md: Path, fig: Path) -> None:
    s = result["summary"]
    lines = [
        *section_header(f"mvltl experiment ablation {budget.cli_args()}", result["timing"], result["csv"]),
        f"{scen.title} (`{Path(scen.spec).name}`, g2 sealed). The tube reward (D-RRT*) and NED under the paper's "
        f"protocol (no split, no lookahead, n̄ nominal) and with one factor changed at a time. Every variant has "
        f"the same total environment steps ({budget.steps:,} × the plan's {s['tube']['policies']} segments), dealt "
        f"equally over its own pieces; {budget.seeds} seed(s), {budget.points} points, {budget.episodes} monitored "
        f"episodes of the chained policy per point (success: no collision and violation = the plan's minimum). "
        f"The paper-protocol variants are the learning curves' runs.",
        "",
        "| variant | policies | steps per policy | final success (mean ± std) | success by point | mean over the curve "
        "| policies (all seeds): any own evaluation > 0 / ≥ 90 % |",
        "|---|---|---|---|---|---|---|",
    ]
    for k, v in s.items():
        lines.append(f"| {v['label']} | {v['policies']} | {v['steps_per_policy']:,} | {v['final_mean']:.2f} ± "
                     f"{v['final_std']:.2f} | {' '.join(f'{x:.2f}' for x in v['by_point'])} | {v['auc']:.2f} | "
                     f"{v.get('policies_any', 0)} / {v.get('policies_90', 0)} of {v.get('policies_trained', 0)} |")
    lines += ["", f"Comparisons (A vs B; rule: {RULE}):", ""]
    for x in result["answers"]:
        a, b = s[x["a"]], s[x["b"]]
        lines.append(f"- {x['question']}: A is **{_WORDS[x['verdict']]}** B (final {a['final_mean']:.2f} ± "
                     f"{a['final_std']:.2f} vs {b['final_mean']:.2f} ± {b['final_std']:.2f}; curve mean "
                     f"{a['auc']:.2f} vs {b['auc']:.2f})")
    lines += ["", "Reading (generated from the comparisons): " + " ".join(result["reading"])]
    write_section(md, SECTION, lines, [("ablation", fig)])


class Ablation(Experiment):
    name = "ablation"
    help = ("tube vs NED with and without splitting, n-bar nominal vs step limit, lookahead 0 vs 2 on car "
            "phi1,fin at equal total steps (the protocol options are not used: the variants are protocols)")
    measure = staticmethod(ablation)
    runs_for = staticmethod(runs_for)

    def episodes(self, budget, runs):
        return len(runs) * budget.points * budget.episodes

    def summary(self, result):
        lines = [f"{v['label']:<34} final success {v['final_mean']:.2f} ± {v['final_std']:.2f}"
                 for v in result["summary"].values()]
        return lines + [f"{x['question']}: {x['verdict']}" for x in result["answers"]]
