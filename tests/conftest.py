"""What the tests share: the ``wfmon`` command run in this process.

``cli("simulate", "-q", ...)`` runs the CLI's ``main`` here, as a user's shell would run ``wfmon``, and returns
its exit status and output (captured at the file descriptors, so what joblib's workers print is caught too).
In this process a command costs no interpreter start and no import of torch, numba, Hydra and pandas (some
4 s a command on two cores); the tests about processes themselves (a kill, Ctrl-C, a launcher, the workers)
use :mod:`cli_run`'s subprocess instead. Tests of a minute or more are marked ``slow``
(``pytest -m "not slow"`` leaves them out).
"""

from __future__ import annotations

import gc
import sys
from dataclasses import dataclass

import pytest


@dataclass
class Run:
    returncode: int
    stdout: str
    stderr: str


@pytest.fixture
def cli(capfd):
    """Run ``wfmon ARGS`` in this process; a :class:`Run` with its exit status, stdout and stderr."""
    from wfmon.cli import main as app
    from wfmon.runtime import release_slot

    def run(*args: str) -> Run:
        capfd.readouterr()  # what came before is not this command's
        saved = sys.argv
        sys.argv = ["wfmon", *map(str, args)]
        code: int = 0
        try:
            app.main()
        except SystemExit as exc:
            code = exc.code if isinstance(exc.code, int) else int(exc.code is not None)
        finally:
            sys.argv = saved
            release_slot()  # a command's compute slot ends with it, as its process would
            gc.unfreeze()  # main's exit froze every object (its process would end there); these tests go on
        out = capfd.readouterr()
        return Run(code, out.out, out.err)

    return run
