"""Training runs of the learning experiments, shared between them and cached on disk.

A ``Run`` is one method (``METHODS``) trained on one scenario's world with one seed, one step
budget and one ``Protocol`` (split, lookahead, n-bar: the same for every method). It lives in
``<root>/<scenario>/<world>/<method>/<protocol tag>/steps<S>_seed<k>/`` as an ordinary
``mvltl train`` folder (``train.json``, one sub-folder per policy), so ``mvltl run`` / ``eval``
work on it too. A run whose ``train.json`` records the same configuration is not trained again:
the experiments share runs (the efficiency study reads the learning-curve runs) and an
interrupted experiment resumes (unfinished jobs continue from their checkpoints).

Every policy keeps snapshots (``TrainConfig.snapshot_every``) at ``points`` equally spaced step
counts; ``evaluate_snapshots`` rebuilds the whole chained policy at each point (each policy: its
best snapshot so far by its own periodic evaluation, the rule ``mvltl train`` uses for
``model.zip``) and runs it under the monitor, which gives learning curves of the *task* (not of
one segment) at equal total environment steps for every method.
"""
from __future__ import annotations

import contextlib
import json
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Sequence

from mvltl.monitor import EVAL_EPISODE_SEED

from .scenarios import METHODS, Budget, Protocol, Scenario

__all__ = ["Run", "PLAN_CLEARANCE", "plan_world", "world_spec", "train_runs", "evaluate_snapshots", "own_evaluation_counts",
           "snapshot_steps"]

#: Margin (m) the experiments plan with around the robot, as ``mvltl demo`` (policies track the
#: plan with some error).
PLAN_CLEARANCE = 0.1
#: Seeds of the evaluation episodes (different from the training runs' own evaluations).
EPISODE_SEED = EVAL_EPISODE_SEED
#: How a point picks each policy's snapshot (``_snapshot``); part of the cache key of curve.json.
SELECTION = "best-so-far"
#: A run of seed k trains with base seed ``RUN_SEED_STRIDE * k`` (a prime stride: the pieces'
#: seeds of different runs never coincide; ``training.tasks.PIECE_SEED_STRIDE``).
RUN_SEED_STRIDE = 1_000_003


def _slug(method: str) -> str:
    return method.lower().replace("*", "star").replace("-", "_")


def world_spec(scenario: Scenario, world: str):
    """The spec of ``scenario``'s ``world`` with the scenario's task."""
    from mvltl.planning import load_spec, parse_spec

    path = scenario.spec_file(world)
    data = json.loads(load_spec(path).to_json())
    data["task"] = scenario.task
    return parse_spec(json.dumps(data), path)


def plan_world(scenario: Scenario, world: str, root: Path):
    """The plan of ``scenario`` in its ``world`` ("sealed" or "feasible"), made once and kept in
    ``<root>/<scenario>/<world>/plan.json`` (planner seed 0, clearance ``PLAN_CLEARANCE``)."""
    from mvltl.planning import Plan, plan

    path = root / scenario.name / world / "plan.json"
    if path.exists():
        return Plan.load(path)
    result = plan(world_spec(scenario, world), seed=0, clearance=PLAN_CLEARANCE)
    if not result.found:
        raise RuntimeError(f"{scenario.name} ({world}): the planner found no plan")
    result.save(path)
    return result


@dataclass(frozen=True)
class Run:
    scenario: Scenario
    world: str
    method: str
    seed: int
    steps: int               # per policy for per-piece methods; the whole-task total is steps x pieces
    points: int
    eval_episodes: int
    learning_starts: int | None = None
    early_stop: bool = True
    protocol: Protocol = Protocol()

    @classmethod
    def for_budget(cls, scenario: Scenario, world: str, method: str, seed: int, budget: Budget,
                   protocol: Protocol = Protocol()) -> "Run":
        """The run of the learning curves (``budget.steps``, ``budget.points``)."""
        return cls(scenario, world, method, seed, budget.steps, budget.points, budget.eval_episodes,
                   budget.learning_starts, protocol=protocol)

    @property
    def reward(self) -> str:
        return METHODS[self.method]

    @property
    def whole_task(self) -> bool:
        from mvltl.training.tasks import WHOLE_TASK_REWARDS

        return self.reward in WHOLE_TASK_REWARDS

    def folder(self, root: Path) -> Path:
        return (root / self.scenario.name / self.world / _slug(self.method) / self.protocol.tag
                / f"steps{self.steps}_seed{self.seed}")

    def config(self, pieces: int):
        """The training config: our defaults, no restarts (a restart would hide steps from the
        curves), snapshots at ``points`` equal steps, the protocol's split, lookahead and n-bar;
        whole-task runs get ``pieces`` times the steps."""
        from mvltl.training.config import TrainConfig

        per_policy = self.steps * (pieces if self.whole_task else 1)
        every = max(1, per_policy // self.points)
        # Checkpoints hold the replay buffer (tens of MB): about every 5 k steps, on a snapshot.
        checkpoint_every = every * max(1, -(-5_000 // every))
        changes = dict(steps=every * self.points, snapshot_every=every, eval_every=every,
                       eval_episodes=self.eval_episodes, checkpoint_every=checkpoint_every, restart_after=0,
                       target_success=1.0 if self.early_stop else None,
                       split_length=float(self.protocol.split_length), lookahead=self.protocol.lookahead,
                       n_bar=self.protocol.n_bar)
        if self.learning_starts is not None:
            changes["learning_starts"] = self.learning_starts
        if self.protocol.dynamics != "nominal":      # nominal: the config's default (None), as before
            changes["dynamics"] = self.protocol.dynamics
        return TrainConfig.for_protocol(self.protocol.learner, **changes)

    def _pieces(self, root: Path) -> int:
        """Policies of a per-piece run of this protocol (the plan's pieces at its split_length)."""
        from mvltl.pieces import chain_pieces

        return len(chain_pieces(plan_world(self.scenario, self.world, root), self.protocol.split_length))

    def jobs(self, root: Path):
        """(plan, spec, the ``SegmentJob`` list) of this run."""
        from mvltl.training.tasks import jobs_for_plan

        plan = plan_world(self.scenario, self.world, root)
        spec = world_spec(self.scenario, self.world)
        return plan, spec, jobs_for_plan(plan, spec, self.scenario.robot, self.reward, self.config(self._pieces(root)),
                                         str(self.folder(root).resolve()), seed=RUN_SEED_STRIDE * self.seed, laps=1)

    def manifest(self, root: Path) -> dict | None:
        """The run's ``train.json`` when it finished with this configuration, else None."""
        from mvltl.training.manifest import MANIFEST

        try:
            m = json.loads((self.folder(root) / MANIFEST).read_text())
        except (OSError, json.JSONDecodeError):
            return None
        pieces = self._pieces(root)
        from mvltl.training.config import TrainConfig

        # Read through TrainConfig: a field added since (at its default) keeps the cache valid.
        try:
            recorded = TrainConfig.from_dict(m.get("config") or {}).to_dict()
        except ValueError:
            return None
        if recorded != self.config(pieces).to_dict() or len(m.get("results", [])) != (1 if self.whole_task else pieces):
            return None
        if any(r.get("status") != "ok" for r in m["results"]):
            return None
        return m


def own_evaluation_counts(runs: Sequence[Run], root: Path, key: Callable[[Run], str]) -> dict[str, dict]:
    """Per ``key(run)``, over its (finished) runs: how many policies they trained, how many of
    them succeeded in any of their own periodic evaluations and how many reached 90 % there (each
    piece's ``best_success``). A chain succeeds only when every one of its policies does, so these
    say why a chain's success is 0."""
    out: dict[str, dict] = {}
    for run in runs:
        manifest = run.manifest(root)
        if manifest is None:
            continue
        best = [float(r.get("best_success") or 0.0) for r in manifest["results"]]
        c = out.setdefault(key(run), dict(policies_trained=0, policies_any=0, policies_90=0))
        c["policies_trained"] += len(best)
        c["policies_any"] += sum(b > 0 for b in best)
        c["policies_90"] += sum(b >= 0.9 for b in best)
    return out


def train_runs(runs: Sequence[Run], root: Path, workers: int = 2, progress: bool = True,
               trainer: str = "batched", overall=None) -> list[dict]:
    """Train every run not finished yet, all their jobs in one pool (``workers`` at a time;
    ``mvltl.training.train_plans``); returns each run's manifest (``train.json`` content), in
    order. A failed job fails the experiment with its error (rerunning the command resumes the
    unfinished jobs). ``overall``: the command's overall bar (``progress.Overall``), which then
    replaces the per-piece bars and counts the training time."""
    from mvltl.locking import folder_lock

    # The cache is shared by the experiments: one process at a time trains into it.
    with folder_lock(root, "mvltl experiment (training runs)"):
        return _train_runs(runs, root, workers, progress, trainer, overall)


def _train_runs(runs: Sequence[Run], root: Path, workers: int, progress: bool, trainer: str, overall) -> list[dict]:
    from mvltl.training.config import TrainConfig
    from mvltl.training.plans import PlanTraining, train_plans

    requests = []
    for run in runs:
        if run.manifest(root) is None:
            plan, spec, jobs = run.jobs(root)
            requests.append(PlanTraining(plan, spec, run.scenario.robot, run.reward, TrainConfig.from_dict(jobs[0].config),
                                         run.folder(root), laps=1, jobs=jobs,
                                         extra=dict(experiment=dict(scenario=run.scenario.name, world=run.world,
                                                                    method=run.method, seed=run.seed, steps=run.steps,
                                                                    protocol=run.protocol.tag))))
    if requests:
        # Under the command's overall bar (progress.py) the per-piece bars would only clutter it.
        timing = overall.training() if overall is not None else contextlib.nullcontext()
        with timing:
            manifests = train_plans(requests, workers=workers, resume=True,
                                    progress=progress and overall is None, trainer=trainer)
        failed = [r for m in manifests for r in m["results"] if r.get("status") != "ok"]
        if failed:
            raise RuntimeError(f"{len(failed)} training job(s) failed, e.g. {failed[0].get('name')}: "
                               f"{failed[0].get('error')} (rerun the experiment to resume)")
    return [run.manifest(root) for run in runs]


def snapshot_steps(manifest: dict) -> list[int]:
    """Per-policy step counts of the evaluation points of a run."""
    cfg = manifest["config"]
    every = int(cfg["snapshot_every"])
    return [every * k for k in range(1, int(cfg["steps"]) // every + 1)]


def _snapshot(job_dir: Path, steps: int) -> tuple[Path, float]:
    """The policy a run would deploy after ``steps`` steps and its own evaluation return: the
    snapshot of its best periodic evaluation so far (ties: the later one), as ``mvltl train``
    keeps ``model.zip``; the same rule for every method. A policy that stopped early keeps its
    last snapshot."""
    import csv

    with (job_dir / "log.csv").open() as f:
        rows = [r for r in csv.DictReader(f) if int(r["steps"]) <= steps]
    snaps = {int(p.stem.split("_")[1]): p for p in (job_dir / "snapshots").glob("model_*.zip")}
    rows = [r for r in rows if int(r["steps"]) in snaps]
    if not rows:
        raise FileNotFoundError(f"{job_dir}: no evaluated snapshot at or before {steps} steps")
    best = rows[max(range(len(rows)), key=lambda i: (float(rows[i]["eval_success"]), i))]
    return snaps[int(best["steps"])], float(best["eval_return"])


def _evaluate_one(folder: str, episodes: int) -> list[dict]:
    """Every evaluation point of the run in ``folder`` (in a worker process)."""
    import os

    os.environ.setdefault("OMP_NUM_THREADS", "1")
    import numpy as np
    import torch

    from mvltl.chain import ChainedPolicy, evaluate_chain
    from mvltl.training.manifest import read_manifest
    from mvltl.training.tasks import SegmentJob

    torch.set_num_threads(1)
    manifest = read_manifest(folder)
    jobs = [SegmentJob(**e["job"]) for e in manifest["jobs"]]
    points = []
    for k, steps in enumerate(snapshot_steps(manifest), start=1):
        chosen = [_snapshot(Path(j.out_dir), steps) for j in jobs]
        policy = ChainedPolicy.from_files(jobs, [path for path, _ in chosen], laps=int(manifest.get("laps", 1)))
        ev = evaluate_chain(policy, episodes, seed=EPISODE_SEED, progress=False)
        returns = [ret for _, ret in chosen]
        points.append(dict(point=k, steps_per_policy=steps, total_steps=steps * len(jobs),
                           success_rate=ev["success_rate"], mean_violation=ev["mean_violation"],
                           collisions=ev["collisions"], timeouts=ev["timeouts"], plan_minimum=ev["plan_minimum"],
                           mean_return=float(np.mean(returns)) if returns else None, episodes=episodes,
                           runs=ev["runs"]))
    return points


def evaluate_snapshots(runs: Sequence[Run], root: Path, episodes: int, workers: int = 2,
                       progress: bool = True) -> list[list[dict]]:
    """The learning curve of each (trained) run: at every snapshot point the chained policy's
    success rate, monitored violation, collisions over ``episodes`` episodes and the policies'
    own mean return. Cached per run in ``curve.json``; ``workers`` runs evaluated at once."""
    from mvltl.atomic import atomic_write_text

    out: list[list[dict] | None] = [None] * len(runs)
    todo = []
    for i, run in enumerate(runs):
        f = run.folder(root) / "curve.json"
        try:
            cached = json.loads(f.read_text())
            if cached.get("episodes") == episodes and cached.get("selection") == SELECTION:
                out[i] = cached["points"]
                continue
        except (OSError, json.JSONDecodeError):
            pass
        todo.append(i)
    if todo:
        import multiprocessing as mp

        bar = None
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=len(todo), desc="evaluate chains", unit="run")
        with ProcessPoolExecutor(max_workers=workers, mp_context=mp.get_context("spawn")) as pool:
            futures = {pool.submit(_evaluate_one, str(runs[i].folder(root)), episodes): i for i in todo}
            for fut in futures:
                i = futures[fut]
                out[i] = fut.result()
                atomic_write_text(runs[i].folder(root) / "curve.json",
                                  json.dumps(dict(episodes=episodes, selection=SELECTION, points=out[i]), indent=1) + "\n")
                if bar is not None:
                    bar.update(1)
        if bar is not None:
            bar.close()
    return out  # type: ignore[return-value]
