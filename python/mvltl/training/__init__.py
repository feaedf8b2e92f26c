"""Training the segment policies (paper Sec. IV-C, "Distributed DRL"); see docs/training.md.

* ``plans``       ``train_plan`` / ``train_plans``: the entry point (plan -> jobs -> training ->
  ``train.json``) of ``mvltl train``, ``mvltl finetune`` and the experiments
* ``config``      ``TrainConfig`` (SAC hyper-parameters and bookkeeping), ``load_config``
* ``tasks``       ``SegmentJob``, ``jobs_for_plan``, the env a job trains in (the segment
  geometry it uses is ``mvltl.pieces``)
* ``batched``     ``BatchedSAC``: K SAC learners as stacked tensors, one batched matmul per layer
* ``group``       ``train_group``: a group of pieces trained in lockstep by one ``BatchedSAC``
* ``run``         ``PieceRun``: one piece's steps and end, the same for both trainers (evaluations,
  log, snapshots, restarts, checkpoints, curve, model, result), over a ``PieceTrainer``
* ``worker``      ``train_segment``: one SB3 SAC run (the ``--trainer sb3`` reference)
* ``checkpoint``  checkpoints (atomic, through ``mvltl.atomic``)
* ``pool``        ``train_jobs``: groups (or single jobs) in parallel, local processes or Ray
* ``manifest``    ``train.json`` of a training folder (``write_manifest``, ``model_path``)
* ``handovers``   ``finetune``: hand-over fine-tuning

Importing this package does not import torch; the workers do, in their own processes.
"""
from .config import TrainConfig, load_config
from .plans import PlanTraining, train_plan, train_plans
from .tasks import SegmentJob, jobs_for_plan

__all__ = ["PlanTraining", "SegmentJob", "TrainConfig", "jobs_for_plan", "load_config", "train_plan", "train_plans"]
