"""The real ``wfmon`` command in a subprocess, for the tests about processes (CleanRL's smoke-test pattern)."""

import subprocess
import sys

COMMAND = [sys.executable, "-m", "wfmon.cli"]


def wfmon(*args: str, timeout: int = 300, cwd=None, env=None) -> subprocess.CompletedProcess:
    """Run ``wfmon ARGS`` to its end; stdout and stderr captured as text (``env``: its environment)."""
    return subprocess.run([*COMMAND, *args], capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env)


def start(*args: str, **popen) -> subprocess.Popen:
    """Start ``wfmon ARGS``, by default in a session of its own (so a test can kill its whole process group) with
    its output piped as text; ``popen`` overrides those arguments of :class:`subprocess.Popen`."""
    options = {"stdout": subprocess.PIPE, "stderr": subprocess.PIPE, "text": True, "start_new_session": True}
    return subprocess.Popen([*COMMAND, *args], **{**options, **popen})
