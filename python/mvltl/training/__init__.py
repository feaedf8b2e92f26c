"""Training the segment policies (paper Sec. IV-C, "Distributed DRL"); see docs/training.md.

* ``config``      ``TrainConfig`` (SAC hyper-parameters and bookkeeping), ``load_config``
* ``tasks``       ``SegmentJob``, ``jobs_for_plan``, segment splitting, the env a job trains in
* ``worker``      ``train_segment``: one SAC run (evaluations, checkpoints, log, curve, model)
* ``checkpoint``  checkpoints (atomic, through ``mvltl.atomic``)
* ``pool``        ``train_jobs``: jobs in parallel, local processes or Ray
* ``manifest``    ``train.json`` of a training folder (``write_manifest``)

Importing this package does not import torch; the worker does, in its own process.
"""
from .config import TrainConfig, load_config
from .tasks import SegmentJob, jobs_for_plan

__all__ = ["SegmentJob", "TrainConfig", "jobs_for_plan", "load_config"]
