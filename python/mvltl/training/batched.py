"""K SAC learners in lockstep: stacked weights, one batched matmul per layer over all K.

``BatchedSAC`` holds the actor, both critics and the target critics of K independent SAC runs
(one per slot) as stacked tensors: layer ``l`` of slot ``k`` is ``W[k]`` of a ``(K, in, out)``
tensor, and a forward pass over all slots is one ``torch.baddbmm`` per layer (the two critics are
stacked too: ``2K`` matrices per layer). ``update(batch, ...)`` is exactly one stable-baselines3
``SAC.train`` gradient step per slot (SB3 2.x, ``sac.py``), in SB3's order:

1. actor forward on ``s`` (reparametrised, tanh-squashed Gaussian, log-std clamped to [-20, 2]);
2. entropy coefficient: ``alpha = exp(log_alpha)`` (used below), then one Adam step on
   ``-(log_alpha * (log_pi + target_entropy)).mean()`` (``ent_coef`` "auto" / "auto_<init>");
3. target ``y = r + (1 - terminated) * gamma * (min_c Q'_c(s', a') - alpha * log_pi(a'|s'))``;
4. critics: one Adam step on ``0.5 * sum_c mean (Q_c(s, a) - y)^2``;
5. actor: one Adam step on ``mean(alpha * log_pi - min_c Q_c(s, a_pi))`` through the critics
   *after* their step (weights held fixed: no critic weight gradients are computed here, where
   SB3 computes and discards them);
6. Polyak averaging of the targets with ``tau``.

Slots are independent: every loss is a sum over slots of each slot's own mean, so slot k's
gradients are those of its own loss; Adam is elementwise with a per-slot step count (bias
correction), learning rate, ``gamma``, ``tau`` and target entropy. ``active`` masks slots that do
not update at this step (still in their warm-up): their weights, Adam moments and step counts stay
as they are. Randomness is per slot (one ``torch.Generator`` each), so a slot's run does not
depend on which other slots share the group.

``to_sb3`` / ``from_sb3`` copy one slot to / from an SB3 ``SAC`` (weights, target weights,
``log_ent_coef`` and the three Adam states), so ``model.zip`` files are ordinary SB3 models.
tests/python/test_training.py checks one update against SB3's on the same weights and batch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
import torch

__all__ = ["BatchedSAC", "NumpyActor", "Batch", "ReplayTensor"]

LOG_STD_MIN, LOG_STD_MAX = -20.0, 2.0     # SB3 sac/policies.py
SQUASH_EPS = 1e-6                          # SB3 SquashedDiagGaussianDistribution.epsilon
BETAS, ADAM_EPS = (0.9, 0.999), 1e-8       # torch.optim.Adam defaults (SB3 passes none)
HALF_LOG_2PI = 0.5 * math.log(2 * math.pi)


@dataclass
class Batch:
    """One minibatch per slot: ``obs``/``next_obs`` (K, B, D), ``actions`` (K, B, A), ``rewards``
    and ``dones`` (K, B, 1); ``dones`` is 1 where the episode *terminated* (not truncated)."""

    obs: torch.Tensor
    actions: torch.Tensor
    rewards: torch.Tensor
    next_obs: torch.Tensor
    dones: torch.Tensor


def _shapes(sizes: Sequence[int]) -> list[tuple[int, int]]:
    return list(zip(sizes[:-1], sizes[1:]))


class _Net:
    """G stacked MLPs (ReLU between layers) as one flat ``(G, P)`` tensor of weights and biases;
    ``W_l`` is stored (in, out) so a layer is ``baddbmm(b, x, W)``."""

    def __init__(self, groups: int, sizes: Sequence[int]):
        self.shapes = _shapes(sizes)
        self.size = sum(i * o + o for i, o in self.shapes)
        self.flat = torch.zeros(groups, self.size)

    def layers(self, flat: torch.Tensor):
        off, out = 0, []
        g = flat.shape[0]
        for i, o in self.shapes:
            w = flat[:, off:off + i * o].view(g, i, o)
            off += i * o
            b = flat[:, off:off + o].unsqueeze(1)
            off += o
            out.append((w, b))
        return out

    def forward(self, x: torch.Tensor, flat) -> torch.Tensor:
        """The MLP at ``x`` (G, B, in) with the weights ``flat`` (G, P), or their ``layers``."""
        layers = self.layers(flat) if isinstance(flat, torch.Tensor) else flat
        for j, (w, b) in enumerate(layers):
            x = torch.baddbmm(b, x, w)
            if j < len(layers) - 1:
                x = x.relu_()          # in place: baddbmm's backward does not need its output
        return x

    def init_(self, rows: slice | list[int] | torch.Tensor, generators: Sequence[torch.Generator]) -> None:
        """``nn.Linear``'s default init (U(+-1/sqrt(in)) for weights and biases), per row."""
        with torch.no_grad():
            for r, g in zip(torch.arange(self.flat.shape[0])[rows].tolist(), generators):
                off = 0
                for i, o in self.shapes:
                    bound = 1.0 / math.sqrt(i)
                    self.flat[r, off:off + i * o + o].uniform_(-bound, bound, generator=g)
                    off += i * o + o


class _Adam:
    """torch.optim.Adam (single-tensor path) over a ``(G, P)`` tensor, one step count per row.
    The bias corrections are computed on the host as torch does; when every row has the same
    step count and learning rate (the usual case) the update is torch's own five in-place ops."""

    def __init__(self, like: torch.Tensor):
        self.exp_avg = torch.zeros_like(like)
        self.exp_avg_sq = torch.zeros_like(like)
        self.step = np.zeros(like.shape[0], np.float64)

    def update(self, param: torch.Tensor, grad: torch.Tensor, lr: np.ndarray, active: np.ndarray | None) -> None:
        b1, b2 = BETAS
        with torch.no_grad():
            if active is None:
                self.step += 1
                self.exp_avg.lerp_(grad, 1 - b1)
                self.exp_avg_sq.mul_(b2).addcmul_(grad, grad, value=1 - b2)
            else:
                self.step += active
                mask = torch.from_numpy(active).view(-1, 1)
                self.exp_avg.copy_(torch.where(mask, self.exp_avg.lerp(grad, 1 - b1), self.exp_avg))
                self.exp_avg_sq.copy_(torch.where(mask, self.exp_avg_sq * b2 + (1 - b2) * grad * grad,
                                                  self.exp_avg_sq))
            step = np.maximum(self.step, 1.0)
            step_size = lr / (1 - b1 ** step)
            bc2_sqrt = np.sqrt(1 - b2 ** step)
            if active is None and (step == step[0]).all() and (step_size == step_size[0]).all():
                denom = (self.exp_avg_sq.sqrt() / float(bc2_sqrt[0])).add_(ADAM_EPS)
                param.addcdiv_(self.exp_avg, denom, value=-float(step_size[0]))
                return
            rows = lambda a: torch.from_numpy(a.astype(np.float32)).view(-1, 1)  # noqa: E731
            delta = self.exp_avg / (self.exp_avg_sq.sqrt() / rows(bc2_sqrt) + ADAM_EPS) * rows(step_size)
            if active is not None:
                delta = delta * mask
            param.sub_(delta)

    def rows(self, idx) -> dict:
        return dict(exp_avg=self.exp_avg[idx].clone(), exp_avg_sq=self.exp_avg_sq[idx].clone(),
                    step=self.step[idx].copy())

    def set_rows(self, idx, state: dict) -> None:
        self.exp_avg[idx] = state["exp_avg"]
        self.exp_avg_sq[idx] = state["exp_avg_sq"]
        self.step[idx] = np.asarray(state["step"], np.float64).reshape(-1)

    def clear_rows(self, idx) -> None:
        self.exp_avg[idx] = 0
        self.exp_avg_sq[idx] = 0
        self.step[idx] = 0

    def keep_rows(self, idx: list[int]) -> None:
        """Only rows ``idx``, in that order (the others' slots are gone)."""
        self.exp_avg, self.exp_avg_sq = self.exp_avg[idx].clone(), self.exp_avg_sq[idx].clone()
        self.step = self.step[idx].copy()


class BatchedSAC:
    """K SAC learners with ``obs_dim`` / ``act_dim`` and hidden layers ``net`` (see the module doc).

    Per-slot hyper-parameters are set by ``configure(k, ...)``; ``reset_slot(k, seed)`` gives slot
    k fresh weights (``nn.Linear`` init from its own generator), targets equal to the critics,
    zero Adam states and ``log_alpha = log(ent_init)``.
    """

    def __init__(self, slots: int, obs_dim: int, act_dim: int, net: Sequence[int]):
        self.k, self.obs_dim, self.act_dim, self.net = int(slots), int(obs_dim), int(act_dim), tuple(net)
        k = self.k
        self.actor = _Net(k, [obs_dim, *net, 2 * act_dim])      # head: mu, then log_std
        self.critic = _Net(2 * k, [obs_dim + act_dim, *net, 1])  # rows c*K + k: critic c of slot k
        self.target = torch.zeros_like(self.critic.flat)
        self.log_alpha = torch.zeros(k, 1)
        self.actor_opt, self.critic_opt, self.alpha_opt = (_Adam(self.actor.flat), _Adam(self.critic.flat),
                                                           _Adam(self.log_alpha))
        self.lr = np.full(k, 1e-3)
        self.gamma = torch.full((k, 1, 1), 0.99)
        self.tau = torch.full((k, 1), 0.005)
        self.target_entropy = torch.full((k, 1, 1), -float(act_dim))
        self.learn_alpha = torch.ones(k, dtype=torch.bool)
        self.fixed_alpha = torch.zeros(k, 1)
        self.generators = [torch.Generator().manual_seed(s) for s in range(k)]
        #: per slot, the last gradient step's entropy coefficient, actor and critic losses
        #: (``learner_scalars``; NaN before the first)
        self.last_scalars = torch.full((k, 3), float("nan"))
        self._make_views()

    def learner_scalars(self, k: int) -> dict[str, float]:
        """Slot k's last gradient step, under SB3's names (for TensorBoard; {} before the first)."""
        values = self.last_scalars[k].tolist()
        if math.isnan(values[0]):
            return {}
        return dict(zip(("ent_coef", "actor_loss", "critic_loss"), values))

    def _make_views(self) -> None:
        # Views of the weights for the passes without gradients (they follow in-place updates).
        self._actor_fixed = self.actor.layers(self.actor.flat.detach())
        self._critic_fixed = self.critic.layers(self.critic.flat.detach())
        self._target_fixed = self.critic.layers(self.target)
        # NumPy views of the actor's weights, for the per-step action (batch 1 per slot).
        self._actor_np = [(w.numpy(), b.numpy()) for w, b in self._actor_fixed]

    # ------------------------------------------------------------------ slots
    def configure(self, k: int, *, learning_rate: float, gamma: float, tau: float, ent_coef,
                  target_entropy: float | None = None) -> None:
        self.lr[k], self.gamma[k], self.tau[k] = float(learning_rate), float(gamma), float(tau)
        self.target_entropy[k] = -float(self.act_dim) if target_entropy is None else float(target_entropy)
        self.learn_alpha[k] = isinstance(ent_coef, str)
        if isinstance(ent_coef, str):
            init = float(ent_coef.split("_")[1]) if "_" in ent_coef else 1.0
            self.log_alpha[k] = math.log(init)
        else:
            self.fixed_alpha[k] = float(ent_coef)

    def reset_slot(self, k: int, seed: int) -> None:
        g = self.generators[k] = torch.Generator().manual_seed(int(seed))
        self.actor.init_([k], [g])
        self.critic.init_([k, self.k + k], [g, g])
        self.target[[k, self.k + k]] = self.critic.flat[[k, self.k + k]]
        for opt, rows in ((self.actor_opt, [k]), (self.critic_opt, [k, self.k + k]), (self.alpha_opt, [k])):
            opt.clear_rows(rows)
        self.last_scalars[k] = float("nan")

    def residual_init(self, k: int, spread: float) -> None:
        """Slot k's actor head for a residual policy (``TrainConfig.residual``): the mean's
        weights and bias 0, so ``tanh(mean) = 0`` and the deterministic policy adds nothing to
        the prior; the log std's weights 0 and bias ``log(spread)``, the warm-up's noise."""
        w, b = self.actor.layers(self.actor.flat)[-1]      # views into the flat weights
        a = self.act_dim
        with torch.no_grad():
            w[k].zero_()
            b[k, 0, :a] = 0.0
            b[k, 0, a:] = math.log(spread)

    def _rows(self, k: int) -> list[int]:
        return [k, self.k + k]

    def keep_slots(self, keep: Sequence[int]) -> None:
        """Keep only the slots ``keep`` (slot ``keep[j]`` becomes slot j) with everything an
        update reads or writes: an update costs the slots that are left, not the K the group
        started with (a group's last pieces, once the others are done, train at K' = 1 or 2
        speed). Each slot's run is unchanged: its noise comes from its own generator."""
        keep = [int(k) for k in keep]
        crit = keep + [self.k + k for k in keep]
        self.actor.flat = self.actor.flat[keep].clone()
        self.critic.flat = self.critic.flat[crit].clone()
        self.target = self.target[crit].clone()
        self.log_alpha = self.log_alpha[keep].clone()
        for opt, rows in ((self.actor_opt, keep), (self.critic_opt, crit), (self.alpha_opt, keep)):
            opt.keep_rows(rows)
        self.lr = self.lr[keep].copy()
        self.gamma, self.tau = self.gamma[keep].clone(), self.tau[keep].clone()
        self.target_entropy = self.target_entropy[keep].clone()
        self.learn_alpha, self.fixed_alpha = self.learn_alpha[keep].clone(), self.fixed_alpha[keep].clone()
        self.last_scalars = self.last_scalars[keep].clone()
        self.generators = [self.generators[k] for k in keep]
        self.k = len(keep)
        self._make_views()

    def slot_state(self, k: int) -> dict:
        """Everything of slot k that an update reads or writes (for checkpoints)."""
        r = self._rows(k)
        return dict(actor=self.actor.flat[k].clone(), critic=self.critic.flat[r].clone(), target=self.target[r].clone(),
                    log_alpha=self.log_alpha[k].clone(), actor_opt=self.actor_opt.rows([k]),
                    critic_opt=self.critic_opt.rows(r), alpha_opt=self.alpha_opt.rows([k]),
                    generator=self.generators[k].get_state())

    def load_slot_state(self, k: int, s: dict) -> None:
        r = self._rows(k)
        self.actor.flat[k], self.critic.flat[r], self.target[r] = s["actor"], s["critic"], s["target"]
        self.log_alpha[k] = s["log_alpha"]
        self.actor_opt.set_rows([k], s["actor_opt"])
        self.critic_opt.set_rows(r, s["critic_opt"])
        self.alpha_opt.set_rows([k], s["alpha_opt"])
        self.generators[k].set_state(s["generator"])

    # ------------------------------------------------------------------ forward passes
    def _actor(self, obs: torch.Tensor, flat: torch.Tensor, eps: torch.Tensor):
        """(tanh action, log-prob) of the squashed Gaussian at ``obs`` with noise ``eps``."""
        out = self.actor.forward(obs, flat)
        mu, log_std = out[..., :self.act_dim], out[..., self.act_dim:].clamp(LOG_STD_MIN, LOG_STD_MAX)
        gauss = mu + eps * log_std.exp()
        action = torch.tanh(gauss)
        logp = (-0.5 * eps.pow(2) - log_std - HALF_LOG_2PI).sum(-1, keepdim=True) \
            - torch.log(1 - action.pow(2) + SQUASH_EPS).sum(-1, keepdim=True)
        return action, logp

    def _q(self, obs: torch.Tensor, actions: torch.Tensor, flat) -> torch.Tensor:
        """Q(obs, actions) of both critics of every slot: (2, K, B, 1)."""
        x = torch.cat([obs, actions], -1).repeat(2, 1, 1)
        q = self.critic.forward(x, flat).view(2, self.k, -1, 1)
        return q

    def noise(self, batch: int, draws: int = 1) -> torch.Tensor:
        """Standard normal (draws, K, batch, A), each slot's from its own generator."""
        return torch.stack([torch.randn(draws, batch, self.act_dim, generator=g) for g in self.generators], 1)

    def act(self, obs: np.ndarray, rngs: Sequence[np.random.Generator] | None = None) -> np.ndarray:
        """Actions (K, A) for one observation per slot (K, D): one batched forward, in NumPy (at
        batch 1 per slot, torch's per-op cost would be most of it). With ``rngs`` (one per slot)
        a sample of the squashed Gaussian, each slot's noise from its generator; else tanh(mean)."""
        x = np.asarray(obs, np.float32).reshape(self.k, 1, self.obs_dim)
        for j, (w, b) in enumerate(self._actor_np):
            x = np.matmul(x, w) + b
            if j < len(self._actor_np) - 1:
                np.maximum(x, 0.0, out=x)
        x = x.reshape(self.k, 2 * self.act_dim)
        mu = x[:, :self.act_dim]
        if rngs is None:
            return np.tanh(mu)
        log_std = np.clip(x[:, self.act_dim:], LOG_STD_MIN, LOG_STD_MAX)
        eps = np.stack([rng.standard_normal(self.act_dim) for rng in rngs]).astype(np.float32)
        return np.tanh(mu + eps * np.exp(log_std)).astype(np.float32)

    # ------------------------------------------------------------------ the update
    def imitate(self, b: Batch, active: np.ndarray | None = None) -> None:
        """One behaviour-cloning step of the actors toward the batch's actions: the negative
        log-likelihood of the actions under each actor's Gaussian before the tanh (mean and
        spread both fitted), with the actors' Adam; ``active`` as in ``update``. Fitted to
        warm-up transitions (the prior plus noise) it gives SAC the prior's policy, and about
        its noise, to start from (``TrainConfig.prior_imitation``)."""
        weight = None if active is None else torch.from_numpy(np.asarray(active, np.float32))
        actor_flat = self.actor.flat.requires_grad_(True)
        out = self.actor.forward(b.obs, actor_flat)
        mu, log_std = out[..., :self.act_dim], out[..., self.act_dim:].clamp(LOG_STD_MIN, LOG_STD_MAX)
        u = torch.atanh(b.actions.clamp(-0.995, 0.995))
        per_slot = (0.5 * ((u - mu) * torch.exp(-log_std)).pow(2) + log_std).mean(dim=(1, 2))
        loss = per_slot.sum() if weight is None else (per_slot * weight).sum()
        (grad,) = torch.autograd.grad(loss, actor_flat)
        actor_flat.requires_grad_(False)
        self.actor_opt.update(self.actor.flat, grad, self.lr, None if active is None else np.asarray(active, bool))

    def update(self, b: Batch, active: np.ndarray | None = None, eps: tuple | None = None,
               actor_active: np.ndarray | None = None) -> None:
        """One SAC gradient step for every slot (``active``: bool (K,), None for all), in place.
        ``eps``: the two noise tensors (actions at s, at s'), drawn from the slots' generators
        when None. ``actor_active``: slots whose actor does not step this time (critic warm-up,
        ``TrainConfig.critic_warmup``) are False; None: every active slot's actor steps."""
        batch = b.obs.shape[1]
        eps_pi, eps_next = eps if eps is not None else self.noise(batch, 2).unbind(0)
        if active is not None:
            active = np.asarray(active, bool)
        if actor_active is None:
            actor_active = active
        else:
            actor_active = np.asarray(actor_active, bool) & (True if active is None else active)
            actor_active = None if actor_active.all() else actor_active
        actor_weight = None if actor_active is None else torch.from_numpy(actor_active.astype(np.float32))
        weight = None if active is None else torch.from_numpy(active.astype(np.float32))
        crit_active = None if active is None else np.tile(active, 2)
        actor_flat = self.actor.flat.requires_grad_(True)
        # 1. actions at s (graph kept for the actor loss)
        a_pi, logp = self._actor(b.obs, actor_flat, eps_pi)
        # 2. entropy coefficient (SB3: the value before its step is used below)
        alpha = torch.where(self.learn_alpha.view(-1, 1), self.log_alpha.exp(), self.fixed_alpha).view(-1, 1, 1)
        with torch.no_grad():
            grad_alpha = -(logp.detach() + self.target_entropy).mean(dim=(1, 2)).view(-1, 1)
            alpha_active = self.learn_alpha.numpy() if active is None else self.learn_alpha.numpy() & active
            self.alpha_opt.update(self.log_alpha, grad_alpha, self.lr, None if alpha_active.all() else alpha_active)
            # 3. the TD target from the target critics
            a_next, logp_next = self._actor(b.next_obs, self._actor_fixed, eps_next)
            q_next = self._q(b.next_obs, a_next, self._target_fixed).min(0).values - alpha * logp_next
            y = b.rewards + (1 - b.dones) * self.gamma * q_next
        # 4. critics
        critic_flat = self.critic.flat.requires_grad_(True)
        q = self._q(b.obs, b.actions, critic_flat)
        per_slot = 0.5 * (q - y.unsqueeze(0)).pow(2).mean(dim=(2, 3)).sum(0)      # (K,)
        critic_losses = per_slot.detach()
        loss = per_slot.sum() if weight is None else (per_slot * weight).sum()
        (g_critic,) = torch.autograd.grad(loss, critic_flat)
        critic_flat.requires_grad_(False)
        self.critic_opt.update(self.critic.flat, g_critic, np.tile(self.lr, 2), crit_active)
        # 5. actor, through the updated critics with their weights held fixed
        q_pi = self._q(b.obs, a_pi, self._critic_fixed).min(0).values
        per_slot = (alpha * logp - q_pi).mean(dim=(1, 2))
        loss = per_slot.sum() if actor_weight is None else (per_slot * actor_weight).sum()
        (g_actor,) = torch.autograd.grad(loss, actor_flat)
        actor_flat.requires_grad_(False)
        self.actor_opt.update(self.actor.flat, g_actor, self.lr, actor_active)
        with torch.no_grad():
            now = torch.stack([alpha.view(-1), per_slot.detach(), critic_losses], 1)
            stepped = slice(None) if active is None else torch.from_numpy(active)
            self.last_scalars[stepped] = now[stepped]
        # 6. targets
        with torch.no_grad():
            tau = self.tau.repeat(2, 1)
            if crit_active is not None:
                tau = tau * torch.from_numpy(crit_active).view(-1, 1)
            self.target.mul_(1 - tau).add_(self.critic.flat * tau)

    # ------------------------------------------------------------------ SB3 models
    @staticmethod
    def _linears(module) -> list:
        return [m for m in module.modules() if isinstance(m, torch.nn.Linear)]

    def _sb3_modules(self, model):
        actor = self._linears(model.actor.latent_pi)
        critics = [self._linears(q) for q in model.critic.q_networks]
        targets = [self._linears(q) for q in model.critic_target.q_networks]
        if len(critics) != 2 or [l.out_features for l in actor] != list(self.net):
            raise ValueError(f"the SB3 model has another architecture (net {[l.out_features for l in actor]}, "
                             f"{len(critics)} critics; expected {list(self.net)}, 2)")
        return actor, critics, targets

    def _net_params_to_sb3(self, net: _Net, flat: torch.Tensor, linears: list) -> None:
        for (w, b), lin in zip(net.layers(flat.unsqueeze(0)), linears):
            lin.weight.data.copy_(w[0].T)
            lin.bias.data.copy_(b[0, 0])

    @staticmethod
    def _net_params_from_sb3(linears: list) -> torch.Tensor:
        return torch.cat([t for lin in linears for t in (lin.weight.data.T.reshape(-1), lin.bias.data)])

    def to_sb3(self, k: int, model) -> None:
        """Copy slot k into ``model`` (an SB3 ``SAC`` of the same shapes): weights, targets,
        log_ent_coef and the Adam states of its three optimizers."""
        actor, critics, targets = self._sb3_modules(model)
        layers = self.actor.layers(self.actor.flat[k:k + 1])
        for (w, b), lin in zip(layers[:-1], actor):
            lin.weight.data.copy_(w[0].T)
            lin.bias.data.copy_(b[0, 0])
        w, b = layers[-1]
        a = self.act_dim
        model.actor.mu.weight.data.copy_(w[0, :, :a].T)
        model.actor.mu.bias.data.copy_(b[0, 0, :a])
        model.actor.log_std.weight.data.copy_(w[0, :, a:].T)
        model.actor.log_std.bias.data.copy_(b[0, 0, a:])
        for c in range(2):
            self._net_params_to_sb3(self.critic, self.critic.flat[c * self.k + k], critics[c])
            self._net_params_to_sb3(self.critic, self.target[c * self.k + k], targets[c])
        if model.log_ent_coef is not None:
            model.log_ent_coef.data.copy_(self.log_alpha[k])
        self._adam_to_sb3(self.actor_opt, [k], self.actor, model.actor.optimizer, self._actor_param_order(model))
        self._adam_to_sb3(self.critic_opt, self._rows(k), self.critic, model.critic.optimizer,
                          [p for c in critics for lin in c for p in (lin.weight, lin.bias)])
        if model.ent_coef_optimizer is not None:
            st = self.alpha_opt.rows([k])
            self._set_adam_state(model.ent_coef_optimizer, model.log_ent_coef, st["step"][0],
                                 st["exp_avg"][0].view(1), st["exp_avg_sq"][0].view(1))

    def _actor_param_order(self, model) -> list:
        return list(model.actor.parameters())

    @staticmethod
    def _set_adam_state(opt, p, step, exp_avg, exp_avg_sq) -> None:
        if float(step) == 0:
            opt.state.pop(p, None)
            return
        opt.state[p] = dict(step=torch.tensor(float(step)), exp_avg=exp_avg.clone().view_as(p),
                            exp_avg_sq=exp_avg_sq.clone().view_as(p))

    def _split_actor(self, flat_row: torch.Tensor) -> list[torch.Tensor]:
        """An actor row as SB3's parameter list: latent layers (W^T, b), mu (W, b), log_std (W, b)."""
        layers = self.actor.layers(flat_row.unsqueeze(0))
        out = []
        for w, b in layers[:-1]:
            out += [w[0].T, b[0, 0]]
        w, b = layers[-1]
        a = self.act_dim
        return out + [w[0, :, :a].T, b[0, 0, :a], w[0, :, a:].T, b[0, 0, a:]]

    def _split_critic(self, flat_row: torch.Tensor) -> list[torch.Tensor]:
        out = []
        for w, b in self.critic.layers(flat_row.unsqueeze(0)):
            out += [w[0].T, b[0, 0]]
        return out

    def _adam_to_sb3(self, opt: _Adam, rows: list[int], net: _Net, sb3_opt, params: list) -> None:
        split = self._split_actor if net is self.actor else self._split_critic
        m = [t for r in rows for t in split(opt.exp_avg[r])]
        v = [t for r in rows for t in split(opt.exp_avg_sq[r])]
        step = float(opt.step[rows[0]])
        for p, mi, vi in zip(params, m, v, strict=True):
            self._set_adam_state(sb3_opt, p, step, mi, vi)

    def from_sb3(self, k: int, model) -> None:
        """Slot k from an SB3 ``SAC`` (the inverse of ``to_sb3``; missing Adam states are zeros)."""
        actor, critics, targets = self._sb3_modules(model)
        head_w = torch.cat([model.actor.mu.weight.data, model.actor.log_std.weight.data], 0)
        head_b = torch.cat([model.actor.mu.bias.data, model.actor.log_std.bias.data], 0)
        self.actor.flat[k] = torch.cat([self._net_params_from_sb3(actor), head_w.T.reshape(-1), head_b])
        for c in range(2):
            self.critic.flat[c * self.k + k] = self._net_params_from_sb3(critics[c])
            self.target[c * self.k + k] = self._net_params_from_sb3(targets[c])
        if model.log_ent_coef is not None:
            self.log_alpha[k] = model.log_ent_coef.data.view(1)
        self._adam_from_sb3(self.actor_opt, [k], model.actor.optimizer, self._actor_param_order(model),
                            self._actor_layout)
        self._adam_from_sb3(self.critic_opt, self._rows(k), model.critic.optimizer,
                            [p for c in critics for lin in c for p in (lin.weight, lin.bias)], self._critic_layout)
        if model.ent_coef_optimizer is not None:
            st = model.ent_coef_optimizer.state.get(model.log_ent_coef)
            if st:
                self.alpha_opt.set_rows([k], dict(exp_avg=st["exp_avg"].view(1, 1), exp_avg_sq=st["exp_avg_sq"].view(1, 1),
                                                  step=[float(st["step"])]))
            else:
                self.alpha_opt.clear_rows([k])

    def _actor_layout(self, tensors: list[torch.Tensor]) -> torch.Tensor:
        """SB3's actor parameter list (as from ``_split_actor``) back to one flat row."""
        n = len(self.net)
        body = [t for j in range(n) for t in (tensors[2 * j].T.reshape(-1), tensors[2 * j + 1])]
        mu_w, mu_b, ls_w, ls_b = tensors[2 * n:]
        return torch.cat(body + [torch.cat([mu_w, ls_w], 0).T.reshape(-1), torch.cat([mu_b, ls_b])])

    def _critic_layout(self, tensors: list[torch.Tensor]) -> torch.Tensor:
        return torch.cat([t for j in range(0, len(tensors), 2) for t in (tensors[j].T.reshape(-1), tensors[j + 1])])

    def _adam_from_sb3(self, opt: _Adam, rows: list[int], sb3_opt, params: list, layout) -> None:
        per_row = len(params) // len(rows)
        states = [sb3_opt.state.get(p) for p in params]
        if not all(states):
            opt.clear_rows(rows)
            return
        for j, r in enumerate(rows):
            chunk = states[j * per_row:(j + 1) * per_row]
            shaped = params[j * per_row:(j + 1) * per_row]
            opt.exp_avg[r] = layout([s["exp_avg"].view_as(p) for s, p in zip(chunk, shaped)])
            opt.exp_avg_sq[r] = layout([s["exp_avg_sq"].view_as(p) for s, p in zip(chunk, shaped)])
            opt.step[r] = float(chunk[0]["step"])

    def numpy_actor(self, k: int) -> "NumpyActor":
        """Slot k's deterministic policy as a NumPy forward (evaluations)."""
        return NumpyActor([(w[0].numpy().copy(), b[0, 0].numpy().copy())
                           for w, b in self.actor.layers(self.actor.flat[k:k + 1].detach())], self.act_dim)


class NumpyActor:
    """A deterministic SAC actor (``tanh(mu(obs))``) as NumPy matmuls: ``predict(obs)`` has SB3's
    signature and costs a few microseconds (SB3's ``predict`` costs ~0.1 ms at batch 1)."""

    def __init__(self, layers: list[tuple[np.ndarray, np.ndarray]], act_dim: int):
        self.layers, self.act_dim = layers, int(act_dim)

    @classmethod
    def from_sb3(cls, model) -> "NumpyActor":
        lins = [m for m in model.actor.latent_pi.modules() if isinstance(m, torch.nn.Linear)]
        layers = [(l.weight.detach().numpy().T.astype(np.float32).copy(), l.bias.detach().numpy().astype(np.float32).copy())
                  for l in lins]
        mu = model.actor.mu
        if not isinstance(mu, torch.nn.Linear):
            raise ValueError("NumpyActor: the actor's mean head is not one Linear layer (gSDE / clipped mean)")
        layers.append((mu.weight.detach().numpy().T.astype(np.float32).copy(), mu.bias.detach().numpy().astype(np.float32).copy()))
        return cls(layers, mu.out_features)

    def predict(self, obs, deterministic: bool = True, **_):
        x = np.asarray(obs, np.float32)
        for j, (w, b) in enumerate(self.layers):
            x = x @ w + b
            if j < len(self.layers) - 1:
                np.maximum(x, 0.0, out=x)
        return np.tanh(x[..., :self.act_dim]), None


class ReplayTensor:
    """K replay buffers in one preallocated tensor (K, capacity, 2D + A + 2): obs, action, reward,
    next obs, terminated. Slot k's ring buffer holds its last ``capacity`` transitions."""

    def __init__(self, slots: int, capacity: int, obs_dim: int, act_dim: int):
        self.d, self.a = obs_dim, act_dim
        self.width = 2 * obs_dim + act_dim + 2
        self.data = torch.zeros(slots, capacity, self.width)
        self.np = self.data.numpy()
        self.capacity = np.full(slots, capacity, np.int64)
        self.pos = np.zeros(slots, np.int64)
        self.full = np.zeros(slots, bool)

    def clear(self, k: int, capacity: int | None = None) -> None:
        self.pos[k], self.full[k] = 0, False
        if capacity is not None:
            self.capacity[k] = min(int(capacity), self.data.shape[1])

    def size(self, k: int) -> int:
        return int(self.capacity[k]) if self.full[k] else int(self.pos[k])

    def keep_slots(self, keep: Sequence[int]) -> None:
        """Keep only the buffers of ``keep`` (``BatchedSAC.keep_slots``)."""
        keep = [int(k) for k in keep]
        self.data = self.data[keep].clone()
        self.np = self.data.numpy()
        self.capacity, self.pos, self.full = self.capacity[keep].copy(), self.pos[keep].copy(), self.full[keep].copy()

    def add(self, k: int, obs, action, reward: float, next_obs, terminated: bool) -> None:
        row = self.np[k, self.pos[k]]
        d, a = self.d, self.a
        row[:d] = obs
        row[d:d + a] = action
        row[d + a] = reward
        row[d + a + 1:2 * d + a + 1] = next_obs
        row[-1] = float(terminated)
        self.pos[k] += 1
        if self.pos[k] >= self.capacity[k]:
            self.pos[k], self.full[k] = 0, True

    def sample(self, batch: int, rngs: Sequence[np.random.Generator]) -> Batch:
        """``batch`` uniform indices per slot, each from its own generator (slots with an empty
        buffer get index 0: they are masked out of the update)."""
        idx = np.stack([rng.integers(0, max(1, self.size(k)), size=batch) for k, rng in enumerate(rngs)])
        rows = self.data[torch.arange(len(rngs)).unsqueeze(1), torch.from_numpy(idx)]
        return self.split(rows)

    def split(self, rows: torch.Tensor) -> Batch:
        d, a = self.d, self.a
        return Batch(obs=rows[..., :d], actions=rows[..., d:d + a], rewards=rows[..., d + a:d + a + 1],
                     next_obs=rows[..., d + a + 1:2 * d + a + 1], dones=rows[..., -1:])

    def slot_state(self, k: int) -> dict:
        n = self.size(k)
        return dict(rows=self.data[k, :n].clone(), pos=int(self.pos[k]), full=bool(self.full[k]),
                    capacity=int(self.capacity[k]))

    def load_slot_state(self, k: int, s: dict) -> None:
        n = s["rows"].shape[0]
        self.data[k, :n] = s["rows"]
        self.pos[k], self.full[k], self.capacity[k] = s["pos"], s["full"], s["capacity"]
