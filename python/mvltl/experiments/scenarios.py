"""The tasks, worlds and budgets of the paper's learning experiments (Sec. V).

A ``Scenario`` is one robot + one task of the paper in one workspace, in two variants: the
*sealed* world of the paper (goal g2 walled in, so the task is infeasible) and the *feasible*
world (the same without the sealing walls, for "feasibility generalisation"). ``--budget small``
uses compact worlds (6 x 6 m car, 6 x 6 x 3 m quadrotor) so that an experiment finishes on two
CPU cores in about half an hour; ``--budget paper`` the paper-size cluttered worlds (10 x 10 m,
10 x 10 x 4 m) and more steps and seeds. ``tiny`` is for the tests (seconds; it runs the code,
not a measurement).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

from mvltl.data import example

__all__ = ["PHI1_FIN", "PHI1_INF", "PHI2_FIN", "PHI2_INF", "METHODS", "Scenario", "Budget", "BUDGETS",
           "Protocol", "PROTOCOLS", "DYNAMICS", "protocol", "scenarios_for", "budget"]


PHI1_FIN = "G !o & F (g1 & F (g2 & F (g3 & F ginit)))"
PHI1_INF = "G !o & G F (g1 & F (g2 & F (g3 & F ginit)))"
PHI2_FIN = "G !o & F g1 & F g2 & F g3"
PHI2_INF = "G !o & G F g1 & G F g2 & G F g3"

#: Method name of the paper -> reward of ``mvltl train`` (docs/rewards.md). D-RRT* and NED train
#: one policy per reach-avoid piece of the plan (NED is then the paper's "D-NED"); G-RRT* and TL
#: one policy for the whole task.
METHODS = {"D-RRT*": "tube", "G-RRT*": "g-rrt", "NED": "ned", "TL": "tl"}


@dataclass(frozen=True)
class Scenario:
    """``name``: folder-safe id (``car_phi1_fin``); ``title``: for tables (``car, φ1,fin``);
    ``spec`` / ``feasible_spec``: the sealed and the unsealed world (spec files); ``task``
    overrides the spec's task."""

    name: str
    title: str
    robot: str
    spec: str
    feasible_spec: str
    task: str

    def spec_file(self, world: str) -> str:
        """The spec file of ``world``: "sealed" (the paper's) or "feasible" (walls removed)."""
        if world not in ("sealed", "feasible"):
            raise ValueError(f"unknown world {world!r} (expected 'sealed' or 'feasible')")
        return self.spec if world == "sealed" else self.feasible_spec

    @property
    def finite(self) -> bool:
        return "G F" not in self.task and "GF" not in self.task


def _worlds(size: str) -> dict[str, tuple[str, str]]:
    if size == "paper":
        return {"car": ("car_phi1.yaml", "car_phi1_feasible.yaml"),
                "drone": ("drone_phi2.yaml", "drone_phi2_feasible.yaml")}
    return {"car": ("demo_car.yaml", "demo_car_feasible.yaml"),
            "drone": ("drone_small.yaml", "drone_small_feasible.yaml")}


def scenarios_for(size: str) -> dict[str, Scenario]:
    """The paper's four learning tasks (car: φ1,fin / φ1,inf; quadrotor: φ2,fin / φ2,inf) in the
    worlds of ``size`` ("small" or "paper")."""
    worlds = _worlds(size)
    out = {}
    for robot, phi, fin, inf in (("car", "φ1", PHI1_FIN, PHI1_INF), ("drone", "φ2", PHI2_FIN, PHI2_INF)):
        sealed, feasible = (str(example(f)) for f in worlds[robot])
        for horizon, task in (("fin", fin), ("inf", inf)):
            name = f"{robot}_{phi.replace('φ', 'phi')}_{horizon}"
            out[name] = Scenario(name, f"{'car' if robot == 'car' else 'quadrotor'}, {phi},{horizon}",
                                 robot, sealed, feasible, task)
    return out


@dataclass(frozen=True)
class Protocol:
    """How every method of an experiment is trained: the same for all of them.

    ``split_length``: segments longer than this (m) are cut into pieces of about this length for
    the per-piece methods (D-RRT*, NED), and the whole-task methods (G-RRT*, TL) get ``steps`` x
    (number of pieces); 0: the paper's segments as they are. ``lookahead``: targets of the reward
    in every method's observation (tube, G-RRT*: the waypoints ahead; NED: its goal; TL: its
    next progress region); 0: the paper's bare observation. ``n_bar``: Theorem 1's step count
    that sets r++ of the tube rewards (D-RRT*, G-RRT*): ``"nominal"`` (the segment's L /
    (v_max dt), the paper's) or ``"step-limit"`` (the env's step limit, the ablation).
    ``learner``: the SAC of ``TrainConfig.for_protocol`` every method trains with: ``"paper"``
    (plain SAC from the paper's starts) or ``"product"`` (starts along the path, the residual
    policy over the path-following prior; docs/training.md, "Protocols"). ``dynamics``: the
    physics every method trains and is evaluated in (``envs.dynamics``): ``"nominal"`` or
    ``"perturbed"`` (the robot's preset, where the path-following prior alone fails).
    """

    split_length: float = 0.0
    lookahead: int = 0
    n_bar: str = "nominal"
    learner: str = "paper"
    dynamics: str = "nominal"

    def __post_init__(self) -> None:
        from mvltl.training.config import N_BAR_CHOICES

        if not (isinstance(self.split_length, (int, float)) and self.split_length >= 0):
            raise ValueError(f"split_length must be >= 0 (0: no split), got {self.split_length!r}")
        if isinstance(self.lookahead, bool) or not isinstance(self.lookahead, int) or self.lookahead < 0:
            raise ValueError(f"lookahead must be an integer >= 0, got {self.lookahead!r}")
        if self.n_bar not in N_BAR_CHOICES:
            raise ValueError(f"n_bar must be one of {', '.join(N_BAR_CHOICES)}, got {self.n_bar!r}")
        from mvltl.training.config import PROTOCOLS as LEARNERS

        if self.learner not in LEARNERS:
            raise ValueError(f"learner must be one of {', '.join(LEARNERS)}, got {self.learner!r}")
        if self.dynamics not in DYNAMICS:
            raise ValueError(f"dynamics must be one of {', '.join(DYNAMICS)}, got {self.dynamics!r}")

    @property
    def tag(self) -> str:
        """Folder-safe name: ``split0_look0_nbar-nominal`` (``_product`` appended for that learner,
        ``_perturbed`` for those dynamics)."""
        tag = f"split{self.split_length:g}_look{self.lookahead}_nbar-{self.n_bar}"
        tag = tag if self.learner == "paper" else f"{tag}_{self.learner}"
        return tag if self.dynamics == "nominal" else f"{tag}_{self.dynamics}"

    @property
    def is_default(self) -> bool:
        return self == Protocol()

    @property
    def file_suffix(self) -> str:
        """Suffix of figure and CSV names: empty for the default protocol, else ``_<tag>``."""
        return "" if self.is_default else f"_{self.tag}"

    def section(self, title: str) -> str:
        """A report section's title: ``title`` for the default protocol, else with the tag."""
        return title if self.is_default else f"{title} [{self.tag}]"

    def cli_args(self) -> str:
        """The ``mvltl experiment`` options that select this protocol (for the report)."""
        physics = "" if self.dynamics == "nominal" else f" --dynamics {self.dynamics}"
        nominal = replace(self, dynamics="nominal")
        for name, p in PROTOCOLS.items():
            if p == nominal:
                return f"--protocol {name}{physics}"
        args = f"--split-length {self.split_length:g} --lookahead {self.lookahead} --n-bar {self.n_bar}{physics}"
        return args if self.learner == "paper" else f"--protocol product {args}"

    def describe(self) -> str:
        split = (f"segments cut into pieces of about {self.split_length:g} m" if self.split_length
                 else "the paper's segments (no split)")
        look = f"lookahead {self.lookahead}" if self.lookahead else "no lookahead (the paper's observation)"
        nbar = ("n̄ = nominal steps L / (v_max dt) (the paper's)" if self.n_bar == "nominal"
                else "n̄ = the env's step limit (ablation)")
        learner = ("plain SAC" if self.learner == "paper"
                   else "the product learner (starts along the path, residual policy over the prior)")
        physics = "" if self.dynamics == "nominal" else f", {self.dynamics} dynamics (training and evaluation)"
        return f"{split}, {look}, {nbar}, {learner}{physics}, for every method"


#: The physics a protocol may train in (``--dynamics``; ``envs.dynamics``' named presets).
DYNAMICS = ("nominal", "perturbed")

#: Named protocols (``--protocol``): the paper's (the default) and ours (the pieces and lookahead
#: of ``mvltl train``'s defaults, applied to every method).
PROTOCOLS: dict[str, Protocol] = {
    "paper": Protocol(split_length=0.0, lookahead=0, n_bar="nominal"),
    "pieces": Protocol(split_length=2.5, lookahead=2, n_bar="nominal"),
    "product": Protocol(split_length=0.0, lookahead=2, n_bar="nominal", learner="product"),
}


def protocol(name: str = "paper", **changes) -> Protocol:
    """``PROTOCOLS[name]`` with ``changes`` (``None`` values ignored)."""
    if name not in PROTOCOLS:
        raise ValueError(f"unknown protocol {name!r} (expected one of {', '.join(PROTOCOLS)})")
    return replace(PROTOCOLS[name], **{k: v for k, v in changes.items() if v is not None})


@dataclass(frozen=True)
class Budget:
    """How much of each experiment to run.

    ``steps``: environment steps per policy of the per-piece methods (D-RRT*, NED); the
    whole-task methods (G-RRT*, TL) get ``steps`` times the plan's number of pieces, so every
    method has the same total. ``points``: snapshots along the budget where the whole chained
    policy is evaluated (``episodes`` monitored episodes each). ``eval_episodes``: the training
    runs' own periodic evaluations (early stop at 100 %). ``learning``, ``feasibility``,
    ``efficiency``, ``accepting``: the scenarios of each experiment; ``efficiency_seeds`` /
    ``efficiency_steps`` for the efficiency runs not shared with the learning curves;
    ``phi3_goals``: goals of φ3,fin in the efficiency study (0: left out). ``methods``: the
    methods of the learning curves (``METHODS`` keys; e.g. only D-RRT* and NED for an ablation).
    ``ablation``: the scenario of ``mvltl experiment ablation`` (``ablation.py``). ``sweep``: the
    scenarios of the budget sweep (``sweep.py``) and ``sweep_multiples`` the multiples of
    ``steps`` it reports (one run to the largest, a snapshot at every multiple of ``steps``).
    """

    name: str
    world: str
    steps: int
    seeds: int
    points: int
    episodes: int
    eval_episodes: int
    learning: tuple[str, ...]
    feasibility: tuple[str, ...]
    feasibility_steps: int
    feasibility_episodes: int
    efficiency: tuple[str, ...]
    efficiency_steps: int
    efficiency_seeds: int
    phi3_goals: int
    accepting: str
    random_episodes: int
    infeasibility_trials: int
    learning_starts: int | None = None
    overrides: dict = field(default_factory=dict)
    ablation: str = "car_phi1_fin"
    methods: tuple[str, ...] = tuple(METHODS)
    sweep: tuple[str, ...] = ("car_phi1_fin",)
    sweep_multiples: tuple[int, ...] = (1, 3, 10)

    def cli_args(self) -> str:
        """``--budget NAME`` and the overrides (``--seeds``, ``--steps``, ``--methods``) that make
        this budget from the named one, for the report's command lines; other changes (made in
        Python, e.g. the tests') are flagged."""
        base = BUDGETS.get(self.name)
        parts = [f"--budget {self.name}"]
        if base is None:
            return parts[0]
        if self.seeds != base.seeds:
            parts.append(f"--seeds {self.seeds}")
        if self.steps != base.steps:
            parts.append(f"--steps {self.steps}")
        if self.methods != base.methods:
            parts.append(f"--methods {','.join(self.methods)}")
        if replace(self, seeds=base.seeds, steps=base.steps, methods=base.methods) != base:
            parts.append("(and other budget changes made in Python)")
        return " ".join(parts)

    def __post_init__(self) -> None:
        if not self.sweep_multiples or any(isinstance(m, bool) or not isinstance(m, int) or m < 1
                                           for m in self.sweep_multiples) \
                or list(self.sweep_multiples) != sorted(set(self.sweep_multiples)):
            raise ValueError(f"sweep_multiples must be increasing integers >= 1, got {self.sweep_multiples!r}")
        unknown = [m for m in self.methods if m not in METHODS]
        if unknown or not self.methods:
            raise ValueError(f"unknown method(s) {', '.join(unknown) or '(none given)'} "
                             f"(expected some of {', '.join(METHODS)})")


BUDGETS: dict[str, Budget] = {
    "tiny": Budget("tiny", "small", steps=300, seeds=1, points=2, episodes=1, eval_episodes=1,
                   learning=("car_phi1_fin",), feasibility=("car_phi1_fin",), feasibility_steps=300,
                   feasibility_episodes=1, efficiency=("car_phi1_fin",), efficiency_steps=300,
                   efficiency_seeds=1, phi3_goals=0, accepting="car_phi1_fin", random_episodes=2,
                   infeasibility_trials=2, learning_starts=100, sweep_multiples=(1, 2)),
    "small": Budget("small", "small", steps=10_000, seeds=3, points=5, episodes=5, eval_episodes=5,
                    learning=("car_phi1_fin",), feasibility=("car_phi1_fin",), feasibility_steps=15_000,
                    feasibility_episodes=20, efficiency=("car_phi1_fin",),
                    efficiency_steps=20_000, efficiency_seeds=1, phi3_goals=0, accepting="car_phi1_fin",
                    random_episodes=20, infeasibility_trials=50, sweep_multiples=(1, 3)),
    "paper": Budget("paper", "paper", steps=30_000, seeds=3, points=6, episodes=20, eval_episodes=20,
                    learning=("car_phi1_fin", "car_phi1_inf", "drone_phi2_fin", "drone_phi2_inf"),
                    feasibility=("car_phi1_inf", "drone_phi2_inf"), feasibility_steps=60_000,
                    feasibility_episodes=50, efficiency=("car_phi1_fin", "drone_phi2_fin"),
                    efficiency_steps=60_000, efficiency_seeds=3, phi3_goals=12, accepting="car_phi1_fin",
                    random_episodes=100, infeasibility_trials=50, sweep=("car_phi1_fin", "drone_phi2_fin")),
}


def budget(name: str, **changes) -> Budget:
    """``BUDGETS[name]`` with ``changes`` (``None`` values ignored)."""
    if name not in BUDGETS:
        raise ValueError(f"unknown budget {name!r} (expected one of {', '.join(BUDGETS)})")
    return replace(BUDGETS[name], **{k: v for k, v in changes.items() if v is not None})
