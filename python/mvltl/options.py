"""The range of every numeric command-line option, in one table, and the argparse types that check
them where they are parsed.

``option("episodes")`` is an argparse ``type=``: it turns the text into the option's kind and
refuses a value outside its range with a message that names the range, so ``mvltl eval
--episodes -3`` ends at once with exit 2 (``argument --episodes: '-3': expected an integer in
[1, 1000000]``) instead of reporting "success 0/-3", and ``--episodes 1000000000`` or ``nan``
seconds never start a run that cannot end. The bounds are the ones a run can honour on one
machine; the planner's options (iterations, time limit, beta, step) take the planner's own
ranges (``_core.PLANNER_OPTION_RANGES``, the C++ table the spec loader checks too).
"""
from __future__ import annotations

import argparse
import math
from typing import Callable

__all__ = ["LIMITS", "option"]


def _planner(key: str, what: str) -> tuple[type, float | tuple[float], float, str]:
    """A ``LIMITS`` entry from the planner's range of ``key``."""
    from mvltl import _core

    r = _core.PLANNER_OPTION_RANGES[key]
    return (int if r["integer"] else float, (r["min"],) if r["min_open"] else r["min"],
            math.inf if r["inf_allowed"] else r["max"], what)


#: name -> (int or float, lowest, highest, what the value is). Float ranges exclude NaN and the
#: infinities; ``lowest`` is inclusive unless it is given as the open bound ``(value,)``.
LIMITS: dict[str, tuple[type, float | tuple[float], float, str]] = {
    "episodes": (int, 1, 1_000_000, "an integer"),
    "seed": (int, 0, 2**31 - 1, "a seed"),
    "plan_seed": (int, 0, 2**64 - 1, "a seed"),            # the planner's seed is 64 bits (as mvplan)
    "laps": (int, 0, 10_000, "an integer"),
    "workers": (int, 1, 256, "a number of processes"),
    "steps": (int, 1, 1_000_000_000, "a number of steps"),
    "slots": (int, 1, 64, "a number of slots"),
    "rounds": (int, 0, 100, "a number of rounds"),
    "seeds": (int, 1, 1_000, "a number of seeds"),
    "trials": (int, 1, 100_000, "a number of trials"),
    "goals": (int, 1, 64, "a number of goals"),
    "iterations": _planner("iterations", "a number of iterations"),
    "states": (int, 0, 10_000_000, "a size limit (0: none)"),
    "lookahead": (int, 0, 64, "a number of targets"),
    "time_limit": _planner("time_limit", "a number of seconds"),
    "time_limit_or_none": (float, 0.0, 1e7, "a number of seconds (0: none)"),
    "rate": (float, (0.0,), 1e9, "a number of steps per second"),
    "length": (float, 0.0, 1e6, "a length in metres"),
    "probability": (float, 0.0, 1.0, "a probability"),
    "beta": _planner("beta", "a weight (inf: violation first)"),
    "clearance": (float, 0.0, 100.0, "a margin in metres"),
    "step": _planner("step", "a length in metres"),
}


def _bounds_text(kind: type, lo, hi: float) -> str:
    if isinstance(lo, tuple):
        return f"in ({lo[0]:g}, {hi:g}]"
    if kind is int:
        return f"in [{int(lo)}, {int(hi)}]"
    return f"in [{lo:g}, {hi:g}]"


def option(name: str) -> Callable[[str], int | float]:
    """The argparse ``type=`` of the option ``name`` of ``LIMITS``."""
    kind, lo, hi, what = LIMITS[name]

    def parse(text: str) -> int | float:
        bad = argparse.ArgumentTypeError(f"{text!r}: expected {what} {_bounds_text(kind, lo, hi)}")
        try:
            value = float(text) if kind is float else int(text, 10)
        except (TypeError, ValueError):
            raise bad from None
        if kind is float and math.isnan(value) or (math.isinf(value) and value != hi):
            raise bad
        low = lo[0] if isinstance(lo, tuple) else lo
        if value > hi or value < low or (isinstance(lo, tuple) and value == low):
            raise bad
        return value

    parse.__name__ = name          # argparse names the type in its messages
    return parse
