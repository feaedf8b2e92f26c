"""Files that ship with the package: the example specs (and their maps).

A wheel carries them in ``mvltl/examples`` (CMake's ``install(DIRECTORY examples/ ...)``); a
source checkout has them in ``examples/`` at its root, which an editable install prefers so
that edits show at once. Code finds them here instead of walking up from its own file.
"""
from __future__ import annotations

from pathlib import Path

__all__ = ["examples_dir", "example"]


def examples_dir() -> Path:
    """The folder of the example specs: the source checkout's ``examples/`` when this package
    runs from one, else ``examples`` inside the installed package."""
    import mvltl

    checkout = Path(__file__).resolve().parents[2] / "examples"
    if (checkout.parent / "python" / "mvltl").is_dir() and checkout.is_dir():
        return checkout
    for folder in mvltl.__path__:
        shipped = Path(folder) / "examples"
        if shipped.is_dir():
            return shipped
    raise FileNotFoundError("the example specs are missing: neither a source checkout's examples/ nor the "
                            "installed package's mvltl/examples exists (reinstall mvltl)")


def example(name: str) -> Path:
    """The path of the example ``name`` (e.g. ``"car_phi1.yaml"``)."""
    path = examples_dir() / name
    if not path.exists():
        raise FileNotFoundError(f"no example {name!r} in {path.parent}")
    return path
