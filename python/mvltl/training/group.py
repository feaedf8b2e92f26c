"""Train a group of pieces in one process, in lockstep, with the batched SAC (``batched.py``).

``train_group(jobs, resume, slots)`` keeps up to ``slots`` pieces training at once (default: all
of the group). Every step, one batched actor forward gives the actions of all slots (a slot in
its warm-up acts with the warm-up prior instead), each slot's env steps (a vector env over the
pieces' own envs: each its start distribution, reward, step limit), the transitions go to one
preallocated replay tensor, and one batched SAC update runs for every slot past its warm-up
(``utd`` / ``train_freq`` as SB3's ``gradient_steps`` / ``train_freq``, per slot). Per piece it
is the SB3 path's run: the same ``run.PieceRun`` sequence of evaluations, log, ``model.zip`` (an
SB3 ``SAC`` file), snapshots, early stop at ``target_success``, restarts with a new seed after
``restart_after`` steps without success, checkpoints and ``result.json``, with the slot as its
``PieceTrainer`` (``_SlotTrainer``). A piece that finishes
frees its slot, and the next piece of the group takes it; once no piece waits, free slots are
dropped from the learner (``compact``), so a group's last pieces update at their own K. A piece
whose folder holds ``release.request`` is checkpointed and handed back (``released``): the local
pool moves pieces so to a worker that has nothing left to do (pool.py).

A checkpoint of a piece is ``ckpt_<steps>_state.pt``: its slot's weights, target weights, Adam
states, entropy coefficient, replay contents, random generators and counters. ``resume=True``
continues every piece from its own checkpoint (the episode in progress then is lost, as in the
SB3 path). One piece failing (a bad config, an env error) does not stop the others; its
``result.json`` says why. Every slot has its own generators (torch for the update's policy noise,
NumPy for the acting noise, minibatches, warm-up and resets), so a piece's run does not depend on its slot or group.
"""
from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from .checkpoint import save_checkpoint_files, save_model
from .run import (RETURN_WINDOW, PieceRun, PieceTrainer, StepOutcome, failure_record, residual_spread, result_record,
                  resume_record, warmup_action, write_result)
from .tasks import SegmentJob, make_eval_env, make_training_env

__all__ = ["train_group"]

TRAINER = "batched"
#: A file the pool writes into a piece's folder to move the piece to another worker (pool.py's
#: balancing): the group checkpoints the piece, frees its slot and reports it ``released``.
RELEASE_REQUEST = "release.request"
RELEASED = "released"
#: Lockstep steps between looks for release requests (one ``stat`` per live piece).
RELEASE_POLL = 100


class _Spaces:
    """A stand-in env with the piece's spaces, for building the SB3 ``SAC`` that ``model.zip`` is
    saved from (SB3 needs spaces, not an env that steps)."""

    def __init__(self, observation_space, action_space):
        import gymnasium as gym

        class Env(gym.Env):
            def reset(self, *, seed=None, options=None):
                raise RuntimeError("not an env to step")

            def step(self, action):
                raise RuntimeError("not an env to step")

        self.env = Env()
        self.env.observation_space, self.env.action_space = observation_space, action_space


class _Slot:
    """One piece in its slot: its envs, run bookkeeping, generator and counters."""

    def __init__(self, job: SegmentJob):
        self.job, self.out, self.cfg = job, Path(job.out_dir), job.train_config
        self.env = self.eval_env = self.run = self.template = None
        self.rng: np.random.Generator | None = None
        self.steps = self.episodes = self.start_steps = 0
        self.ep_return = 0.0
        self.recent: deque = deque(maxlen=RETURN_WINDOW)
        self.obs = None
        self.attempt, self.earlier = 0, []
        kw = self.cfg.sac_kwargs(job.robot)
        self.train_freq, self.gradient_steps = kw["train_freq"], kw["gradient_steps"]

    def close(self) -> None:
        for env in (self.env, self.eval_env):
            if env is not None:
                env.close()
        self.env = self.eval_env = None


class _SlotTrainer(PieceTrainer):
    """Slot ``k`` of the group's batched SAC as its piece's run sees it (a view for one call:
    ``compact`` renumbers the slots)."""

    name = TRAINER

    def __init__(self, model, buffer, slot: _Slot, k: int):
        self.model, self.buffer, self.slot, self.k = model, buffer, slot, k
        self.eval_env = slot.eval_env

    def actor(self):
        return self.model.numpy_actor(self.k)

    def episodes(self) -> int:
        return self.slot.episodes

    def episode_returns(self) -> Iterable[float]:
        return self.slot.recent

    def learner_scalars(self) -> dict[str, float]:
        return self.model.learner_scalars(self.k)

    def save_model(self, path: str) -> None:
        """The slot's policy in an SB3 ``SAC`` (built once per slot: SB3 needs spaces and a seed)."""
        slot = self.slot
        if slot.template is None:
            from stable_baselines3 import SAC

            kw = dict(slot.cfg.sac_kwargs(slot.job.robot), buffer_size=1)
            slot.template = SAC("MlpPolicy", _Spaces(slot.env.observation_space, slot.env.action_space).env,
                                seed=slot.run.seed, device="cpu", verbose=0, **kw)
            slot.template.buffer_size = slot.cfg.buffer_size   # what a later SB3 run of this model gets
        self.model.to_sb3(self.k, slot.template)
        slot.template.num_timesteps, slot.template._episode_num = slot.steps, slot.episodes
        save_model(slot.template, path)

    def save_checkpoint(self, state: dict) -> None:
        import torch

        slot = self.slot
        blob = dict(model=self.model.slot_state(self.k), replay=self.buffer.slot_state(self.k),
                    rng=slot.rng.bit_generator.state, steps=slot.steps, episodes=slot.episodes,
                    recent=list(slot.recent))
        save_checkpoint_files(slot.out, slot.steps, dict(state=("state.pt", lambda tmp: torch.save(blob, tmp))), state)


class _Group:
    def __init__(self, jobs: Sequence[SegmentJob], resume: bool, slots: int):
        self.queue = list(range(len(jobs)))
        self.jobs, self.resume, self.k = list(jobs), resume, slots
        self.results: list[dict | None] = [None] * len(jobs)
        self.slots: list[_Slot | None] = [None] * slots
        self.index: list[int] = [-1] * slots
        self.model = self.buffer = None
        self.dims: tuple[int, int] | None = None

    # ---------------------------------------------------------------- slots come and go
    def fill(self) -> None:
        for k in range(self.k):
            while self.slots[k] is None and self.queue:
                i = self.queue.pop(0)
                self._guarded(k, i, lambda: self._start(k, i))

    def compact(self) -> None:
        """Once no job waits for a slot, drop the free slots from the learner and the buffers
        (``keep_slots``): the pieces still training then update at the cost of their own
        number, not of the group's first size."""
        if self.queue or self.model is None:
            return
        keep = [k for k in range(self.k) if self.slots[k] is not None]
        if not keep or len(keep) == self.k:
            return
        self.model.keep_slots(keep)
        self.buffer.keep_slots(keep)
        self.slots = [self.slots[k] for k in keep]
        self.index = [self.index[k] for k in keep]
        self.k = len(keep)

    def _guarded(self, k: int, i: int, fn, t0: float | None = None) -> None:
        """Run ``fn``; an exception fails job ``i`` (its result.json) and frees slot k."""
        try:
            fn()
        except Exception as e:  # noqa: BLE001 - reported: the other pieces go on
            slot = self.slots[k]
            wall = slot.run.wall() if slot is not None and slot.run is not None else 0.0
            self._finish(k, i, failure_record(self.jobs[i], e, wall))

    def _finish(self, k: int, i: int, result: dict) -> None:
        out = Path(self.jobs[i].out_dir)
        out.mkdir(parents=True, exist_ok=True)
        (out / RELEASE_REQUEST).unlink(missing_ok=True)       # too late: the piece is done here
        write_result(out, result)
        self.results[i] = result
        if self.slots[k] is not None:
            self.slots[k].close()
        self.slots[k], self.index[k] = None, -1

    def _start(self, k: int, i: int) -> None:
        job = self.jobs[i]
        self.index[k] = i
        slot = _Slot(job)                     # parses the config: a bad one fails here
        slot.out.mkdir(parents=True, exist_ok=True)
        self.slots[k] = slot
        record = resume_record(slot.out, TRAINER) if self.resume else None
        slot.env, slot.eval_env = make_training_env(job), make_eval_env(job)
        dims = (int(slot.env.observation_space.shape[0]), int(slot.env.action_space.shape[0]))
        if self.model is None:
            self._build(dims, slot.cfg)
        if dims != self.dims:
            raise ValueError(f"{job.name}: observation/action sizes {dims} differ from its group's {self.dims}")
        if record is not None:
            slot.attempt, slot.earlier = int(record.get("attempt", 0)), list(record.get("earlier_attempts", []))
        self._begin_attempt(k, record)

    def _build(self, dims: tuple[int, int], cfg) -> None:
        import torch

        from .batched import BatchedSAC, ReplayTensor

        torch.set_num_threads(cfg.torch_threads)
        self.dims = dims
        capacity = 1
        for job in self.jobs:
            try:
                c = job.train_config
                capacity = max(capacity, min(c.buffer_size, c.steps))
            except ValueError:
                pass                              # that job fails when it starts
        self.model = BatchedSAC(self.k, dims[0], dims[1], cfg.net)
        self.buffer = ReplayTensor(self.k, capacity, *dims)
        self.batch_size = cfg.batch_size

    def _begin_attempt(self, k: int, record: dict | None) -> None:
        import torch

        slot, model = self.slots[k], self.model
        cfg, job = slot.cfg, slot.job
        if tuple(cfg.net) != model.net or cfg.batch_size != self.batch_size:
            raise ValueError(f"{job.name}: net {list(cfg.net)} / batch {cfg.batch_size} differ from its group's")
        if cfg.use_sde:
            raise ValueError(f"{job.name}: use_sde is not supported by the batched trainer (use --trainer sb3)")
        slot.run = PieceRun(job, slot.out, record, slot.attempt, slot.earlier)
        model.configure(k, learning_rate=cfg.learning_rate, gamma=cfg.discount(job.robot), tau=cfg.tau,
                        ent_coef=cfg.ent_coef,
                        target_entropy=cfg.entropy_target(self.dims[1]))
        self.buffer.clear(k, capacity=min(cfg.buffer_size, cfg.steps))
        slot.recent.clear()
        slot.ep_return = 0.0
        if record is not None:
            blob = torch.load(record["state"], weights_only=False)
            model.load_slot_state(k, blob["model"])
            self.buffer.load_slot_state(k, blob["replay"])
            slot.rng = np.random.default_rng()
            slot.rng.bit_generator.state = blob["rng"]
            slot.steps, slot.episodes = int(blob["steps"]), int(blob["episodes"])
            slot.recent.extend(blob["recent"])
        else:
            slot.rng = np.random.default_rng(slot.run.seed)
            model.reset_slot(k, slot.run.seed)
            slot.steps = slot.episodes = 0
            if job.init_model:        # fine-tuning: the trained policy and its optimisers, an empty buffer
                from stable_baselines3 import SAC

                model.from_sb3(k, SAC.load(job.init_model, device="cpu"))
            elif cfg.residual:        # the deterministic policy starts as the prior
                model.residual_init(k, residual_spread(cfg))
        slot.start_steps = slot.steps
        slot.obs, _ = slot.env.reset(seed=int(slot.rng.integers(2**31)))
        if not slot.run.begin(slot.steps):
            self._end(k)

    def _trainer(self, k: int) -> "_SlotTrainer":
        return _SlotTrainer(self.model, self.buffer, self.slots[k], k)

    # ---------------------------------------------------------------- one step of all slots
    def _after_step(self, k: int) -> None:
        """The piece's sequence at the slot's new step count (``PieceRun.after_step``)."""
        slot = self.slots[k]
        outcome = slot.run.after_step(slot.steps, self._trainer(k))
        if outcome is StepOutcome.RESTART:
            slot.earlier.append(slot.run.restart_summary(slot.steps))
            slot.attempt += 1
            self._begin_attempt(k, None)
        elif outcome is not StepOutcome.GO_ON:
            self._end(k)

    def _end(self, k: int) -> None:
        """The piece is done (``PieceRun.finish``): its result, and its slot freed."""
        slot = self.slots[k]
        self._finish(k, self.index[k], slot.run.finish(slot.steps, slot.start_steps, self._trainer(k)))

    def release_requested(self) -> None:
        """Hand over the pieces whose folder holds a release request: each is checkpointed
        (``resume`` continues it exactly from there, less the episode in progress) and leaves
        the group with a ``released`` result, which tells the pool to train it on."""
        for k, slot in enumerate(self.slots):
            if slot is not None and (slot.out / RELEASE_REQUEST).exists():
                self._guarded(k, self.index[k], lambda: self._release(k))

    def _release(self, k: int) -> None:
        slot = self.slots[k]
        slot.run.release(slot.steps, self._trainer(k))
        self._finish(k, self.index[k], result_record(slot.job, status=RELEASED, steps=slot.steps,
                                                     wall_s=round(slot.run.wall(), 3)))

    def _env_step(self, k: int, action: np.ndarray) -> None:
        slot = self.slots[k]
        obs2, r, terminated, truncated, _info = slot.env.step(action)
        self.buffer.add(k, slot.obs, action, r, obs2, terminated)    # truncation bootstraps (SB3: timeouts)
        slot.ep_return += float(r)
        if terminated or truncated:
            slot.recent.append(slot.ep_return)
            slot.episodes += 1
            slot.ep_return = 0.0
            slot.obs, _ = slot.env.reset(seed=int(slot.rng.integers(2**31)))
        else:
            slot.obs = obs2
        slot.steps += 1

    def step(self) -> None:
        live = [k for k in range(self.k) if self.slots[k] is not None]
        policy = [k for k in live if self.slots[k].steps >= self.slots[k].cfg.learning_starts]
        actions = None
        if policy:
            obs = np.zeros((self.k, self.dims[0]), np.float32)
            for k in live:
                obs[k] = self.slots[k].obs
            actions = self.model.act(obs, [s.rng if s is not None else _IDLE_RNG for s in self.slots])
        for k in live:
            slot = self.slots[k]
            a = actions[k] if k in policy else warmup_action(slot.env.unwrapped, slot.cfg, slot.rng)
            self._guarded(k, self.index[k], lambda: (self._env_step(k, a), self._after_step(k)))
        self._update()

    def _update(self) -> None:
        todo = np.zeros(self.k, np.int64)
        imitate = np.zeros(self.k, np.int64)
        # SAC updates so far, per slot (checkpointed with the Adam states): the imitation comes
        # before the first one, the critic warm-up lasts ``critic_warmup`` of them (a view of the
        # counts, so it follows them through this call's gradient steps).
        updates = self.model.critic_opt.step[:self.k]
        for k, slot in enumerate(self.slots):
            if slot is not None and slot.steps > slot.cfg.learning_starts and slot.steps % slot.train_freq == 0:
                todo[k] = slot.gradient_steps
                if updates[k] == 0 and not slot.job.init_model:   # (fine-tuning keeps its trained policy)
                    imitate[k] = slot.cfg.prior_imitation
        rngs = [s.rng if s is not None else _IDLE_RNG for s in self.slots]
        for g in range(int(imitate.max(initial=0))):   # the prior's policy, before the first update
            mask = imitate > g
            self.model.imitate(self.buffer.sample(self.batch_size, rngs), None if mask.all() else mask)
        warmup = np.array([s.cfg.critic_warmup if s is not None else 0 for s in self.slots])
        for g in range(int(todo.max(initial=0))):
            mask = todo > g
            actor = updates >= warmup
            self.model.update(self.buffer.sample(self.batch_size, rngs), None if mask.all() else mask,
                              actor_active=None if actor.all() else actor)

    def run(self) -> list[dict]:
        self.fill()
        n = 0
        try:
            while any(s is not None for s in self.slots):
                try:
                    self.step()
                    n += 1
                    if n % RELEASE_POLL == 0:
                        self.release_requested()
                except Exception as e:  # noqa: BLE001 - the batched update: every live piece fails
                    for k in range(self.k):
                        if self.slots[k] is not None:
                            self._finish(k, self.index[k], failure_record(self.jobs[self.index[k]], e,
                                                                          self.slots[k].run.wall()))
                self.fill()
                self.compact()
        finally:
            for slot in self.slots:
                if slot is not None:
                    slot.close()
        return [r for r in self.results if r is not None]


_IDLE_RNG = np.random.default_rng(0)


def train_group(jobs: Sequence[SegmentJob], resume: bool = False, slots: int | None = None) -> list[dict]:
    """Train ``jobs`` (same robot, observation size, ``net`` and ``batch_size``) ``slots`` at a
    time (default all) in lockstep; returns their result records in job order (see the module
    doc and run.py for the files each piece writes)."""
    jobs = list(jobs)
    if not jobs:
        return []
    k = len(jobs) if slots is None else max(1, min(int(slots), len(jobs)))
    return _Group(jobs, resume, k).run()
