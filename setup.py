"""The packages, found: every package under ``wfmon/``, and ``conf/`` installed as ``wfmon.conf`` (the Hydra configs,
which ``pyproject.toml``'s ``packages.find`` cannot map from outside ``wfmon/``). Everything else is in
``pyproject.toml``."""

from setuptools import find_packages, setup

setup(packages=[*find_packages(include=["wfmon", "wfmon.*"]), "wfmon.conf"], package_dir={"wfmon.conf": "conf"})
