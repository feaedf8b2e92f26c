"""mvltl: minimally-violating LTL planning and learning.

The C++ engine (``mvltl._core``) translates LTL to Büchi automata and plans; this
package is its Python front end. See README.md and docs/.
"""
from ._core import (
    Buchi,
    Edge,
    Formula,
    LtlSyntaxError,
    TranslationLimitError,
    nnf_formula,
    parse_formula,
    simplify_formula,
    translate,
)
from .planning import Plan, Segment, Spec, SpecError, load_spec, parse_spec, plan

__version__ = "0.1.0"


def __getattr__(name: str):
    # mvltl.envs / mvltl.rewards load on first use: importing PyBullet and gymnasium costs
    # a second that users of the translator and the planner should not pay.
    if name in ("envs", "rewards", "experiments", "plotting"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'mvltl' has no attribute {name!r}")


__all__ = [
    "Buchi",
    "Edge",
    "Formula",
    "LtlSyntaxError",
    "Plan",
    "Segment",
    "Spec",
    "SpecError",
    "TranslationLimitError",
    "load_spec",
    "nnf_formula",
    "parse_formula",
    "parse_spec",
    "plan",
    "simplify_formula",
    "translate",
]
