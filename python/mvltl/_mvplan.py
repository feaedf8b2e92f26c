"""Console-script shim for the C++ CLI ``mvplan``.

The wheel ships the compiled ``mvplan`` binary at ``mvltl/bin/mvplan`` (CMake's
``install(TARGETS mvplan DESTINATION mvltl/bin)``); ``pip`` puts this shim on PATH as
``mvplan`` and it replaces itself with the binary (``os.execv``), so exit codes, stdin/stdout
and signals are the binary's own.

Where the binary is looked for, first hit wins:

1. ``$MVLTL_MVPLAN`` if set (a path to a binary, for trying out another build; when set it is
   the only place looked at, so a typo is an error rather than a silent fall-back);
2. ``bin/mvplan`` in every folder of the package's ``__path__``. A normal install has one
   folder (site-packages/mvltl). A scikit-build-core editable install (redirect mode) has two:
   site-packages/mvltl, which holds what CMake installed (``_core*.so``, ``bin/mvplan``), and
   the source folder python/mvltl;
3. ``build/mvplan`` of the source tree (the plain CMake build of ``make build``), for a
   checkout whose package was never installed.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

__all__ = ["find_mvplan", "main"]

_EXE = "mvplan.exe" if os.name == "nt" else "mvplan"


def _candidates() -> list[Path]:
    env = os.environ.get("MVLTL_MVPLAN")
    if env:
        return [Path(env)]
    out: list[Path] = []
    here = Path(__file__).resolve().parent
    pkg = sys.modules.get(__package__ or "mvltl")  # already imported: we are its submodule
    folders = [Path(p).resolve() for p in getattr(pkg, "__path__", [])]
    if here not in folders:
        folders.append(here)
    out += [f / "bin" / _EXE for f in folders]
    # Source checkout: python/mvltl/_mvplan.py -> <repo>/build/mvplan
    out.append(here.parent.parent / "build" / _EXE)
    return out


def find_mvplan() -> Path:
    """Return the path of the ``mvplan`` binary; raise FileNotFoundError listing where it looked."""
    tried = _candidates()
    for c in tried:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    where = "\n  ".join(str(c) for c in tried)
    raise FileNotFoundError(
        "mvplan binary not found; looked in:\n  " + where + "\n"
        "Build it with `make build` (or `pip install --no-build-isolation -e .`)."
    )


def main() -> None:
    """Entry point of the ``mvplan`` console script: exec the binary with our arguments.
    A Ctrl-C before the exec (the first milliseconds) exits 130 as the binary would, without a
    traceback; ``import mvltl`` is cheap (lazy names) so that window is short."""
    try:
        exe = find_mvplan()
    except KeyboardInterrupt:
        raise SystemExit(130) from None
    except FileNotFoundError as e:
        print(f"mvplan: error: {e}", file=sys.stderr)
        raise SystemExit(127) from None
    argv = [str(exe), *sys.argv[1:]]
    try:
        os.execv(argv[0], argv)
    except OSError as e:  # e.g. wrong architecture, not executable
        print(f"mvplan: error: cannot run {exe}: {e}", file=sys.stderr)
        raise SystemExit(126) from None


if __name__ == "__main__":
    main()
