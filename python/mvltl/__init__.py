"""mvltl: minimally-violating LTL planning and learning.

The C++ engine (``mvltl._core``) translates LTL to Büchi automata and plans; this
package is its Python front end. See README.md and docs/.
"""
from ._core import (
    Buchi,
    Edge,
    Formula,
    LtlSyntaxError,
    nnf_formula,
    parse_formula,
    simplify_formula,
    translate,
)
from .planning import Plan, Segment, Spec, SpecError, load_spec, parse_spec, plan

__version__ = "0.1.0"

__all__ = [
    "Buchi",
    "Edge",
    "Formula",
    "LtlSyntaxError",
    "Plan",
    "Segment",
    "Spec",
    "SpecError",
    "load_spec",
    "nnf_formula",
    "parse_formula",
    "parse_spec",
    "plan",
    "simplify_formula",
    "translate",
]
