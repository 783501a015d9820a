"""Where a relative path in a config is looked for: the folder the command runs in, then the project's checkout.

What a command writes (``outputs/...``, ``evaluate.dir``, ``train.run_dir``, ``train.policy_dir``) goes where the
command runs, as Hydra's outputs do. What it reads by a relative path that is not there (the committed policies,
``results/policies/dqn_ekf_off.pt``, which ``controller=dqn`` names) is looked for next in the project's root:
``$WFMON_HOME`` when it is set, else the checkout this package was installed from (an editable install; a wheel
has no ``results/``). So ``controller=dqn`` flies the committed policy wherever the command runs
(docs/configuration.md "Where files go").
"""

from __future__ import annotations

import os
from pathlib import Path

HOME_VARIABLE = "WFMON_HOME"
COMMITTED_POLICIES = "results/policies"  # the project's trained policies, relative to its root
DEFAULT_POLICY_DIR = "outputs/policies"  # where a training writes its policy unless train.policy_dir says otherwise


def project_root() -> Path | None:
    """``$WFMON_HOME``, else the checkout holding this package (the folder with its ``results/``), else None."""
    home = os.environ.get(HOME_VARIABLE, "")
    if home:
        return Path(home).expanduser().resolve()
    checkout = Path(__file__).resolve().parent.parent
    return checkout if (checkout / "results").is_dir() and (checkout / "pyproject.toml").is_file() else None


def candidates(path: str | os.PathLike) -> list[Path]:
    """The places a path is looked for, in order: itself (absolute, or under the working folder), then under the
    project root when it is relative."""
    path = Path(path).expanduser()
    if path.is_absolute():
        return [path]
    places = [Path.cwd() / path]
    root = project_root()
    if root is not None and root / path not in places:
        places.append(root / path)
    return places


def find_input(path: str | os.PathLike) -> Path | None:
    """The file a config's path names (:func:`candidates`, the first that exists), or None. A file under the
    working folder keeps the path as given; one found under the project root is absolute."""
    if not str(path):
        return None
    for i, place in enumerate(candidates(path)):
        if place.is_file():
            return Path(path).expanduser() if i == 0 else place  # the first: the path itself, as given
    return None


def where_looked(path: str | os.PathLike) -> str:
    """Where :func:`find_input` looked for a missing ``path``, and how to point at the file, as one clause."""
    places = candidates(path)
    looked = " and ".join(str(p) for p in places)
    if Path(path).expanduser().is_absolute():
        return f"looked for {looked}"
    hint = "" if project_root() is not None else (f"; {HOME_VARIABLE}=CHECKOUT looks in a wfmon checkout's files "
                                                  "(its results/policies)")
    return f"looked for {looked}{hint}"
