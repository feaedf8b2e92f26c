"""mvltl: minimally-violating LTL planning and learning.

The C++ engine (``mvltl._core``) translates LTL to Büchi automata and plans; this
package is its Python front end. See README.md and docs/.

Every name below loads on first use (PEP 562): ``import mvltl`` costs nothing, so the
``mvplan`` console script (``mvltl._mvplan``) reaches the binary within milliseconds and a
Ctrl-C right after it starts reaches the binary instead of a Python traceback;
importing numpy (``planning``), PyBullet and gymnasium (``envs``, ``rewards``) costs about a
second that users of one part should not pay for the others.
"""
from __future__ import annotations

import importlib

TYPE_CHECKING = False   # typing.TYPE_CHECKING without importing typing (50 ms of the shim's start)

__version__ = "0.1.0"

#: public name -> the submodule that defines it
_FROM = {
    **dict.fromkeys(["Buchi", "Edge", "Formula", "LtlSyntaxError", "PlannerLimitError", "TranslationLimitError",
                     "nnf_formula", "parse_formula", "simplify_formula", "translate"], "._core"),
    **dict.fromkeys(["Plan", "Segment", "Spec", "SpecError", "load_spec", "parse_spec", "plan"], ".planning"),
}
_SUBMODULES = ("envs", "rewards", "experiments", "plotting")

if TYPE_CHECKING:  # pragma: no cover - for type checkers and IDEs
    from ._core import (Buchi, Edge, Formula, LtlSyntaxError, PlannerLimitError, TranslationLimitError, nnf_formula,
                        parse_formula, simplify_formula, translate)
    from .planning import Plan, Segment, Spec, SpecError, load_spec, parse_spec, plan


def __getattr__(name: str):
    if name in _FROM:
        value = getattr(importlib.import_module(_FROM[name], __name__), name)
        globals()[name] = value
        return value
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'mvltl' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_FROM) | set(_SUBMODULES))


__all__ = sorted(_FROM)
