"""The analysis plan: what the method-level verdicts judge, fixed in a committed file before the flights.

``results/paper/plan.yaml`` (docs/claims.md, "The analysis plan") names the primary and secondary profile, the
method points (filter x penalty level), the training seeds whose networks make each point, the baseline points,
the panels and which wind metric is primary, the test, confirmation and validation seeds, and the statistics
(two-level bootstrap, corrections, alpha). :func:`load_plan` reads and checks it: a missing or unknown key, or a
value of the wrong kind, is one line naming the key and the file. :mod:`wfmon.analysis.methods` applies it.
"""

from __future__ import annotations

import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from wfmon.errors import HarnessError

PLAN_FILE = "plan.yaml"
"""A results folder's plan: ``wfmon plot DIR`` reads ``DIR/plan.yaml`` where there is one."""

_KEYS = {"version", "profiles", "filters", "levels", "networks", "baselines", "metrics", "seeds", "dominance",
         "bootstrap", "map_claim", "noise_claim", "headline", "informed_by_test_rows"}


@dataclass(frozen=True)
class Panel:
    name: str
    column: str
    higher_is_better: bool


@dataclass(frozen=True)
class Plan:
    """A read analysis plan (the file's keys, checked)."""

    path: Path
    primary: str
    secondary: str
    filters: tuple[str, ...]
    levels: dict[str, float]
    training_seeds: dict[str, tuple[int, ...]]
    policy: str  # ``results/policies/dqn_{filter}_{level}{suffix}_s{seed}.pt``
    baselines: tuple[tuple[str, str], ...]  # (controller, penalty)
    flown_over: str
    panels: tuple[Panel, ...]
    wind_primary: str
    wind_secondary: str
    test_seeds: range
    confirmation_seeds: range
    validation_seeds: range
    alpha: float
    resamples: int
    bootstrap_seed: int
    map_column: str
    noise_rates: tuple[float, float]
    keeps: float
    target: dict[str, int]
    informed: tuple[str, ...]

    @property
    def profiles(self) -> tuple[str, str]:
        return self.primary, self.secondary

    @property
    def comparisons(self) -> int:
        """Claim 1's comparisons per filter: every method point against every (baseline point, panel) pair (the
        family of the forest plot's Bonferroni-corrected intervals)."""
        return len(self.levels) * len(self.baselines) * len(self.panels)

    def panels_with(self, wind: str) -> tuple[Panel, ...]:
        """The panels with the wind panel reading ``wind`` (a column: the primary or the secondary metric)."""
        return tuple(Panel(p.name, wind if p.name == "wind_error" else p.column, p.higher_is_better)
                     for p in self.panels)

    def network_file(self, filt: str, level: str, profile: str, seed: int) -> str:
        """The policy file name of one network (``dqn_ekf_low_reference_s3.pt``)."""
        return Path(self.policy.format(filter=filt, level=level, suffix=policy_suffix(profile), seed=seed)).name

    def networks(self, profile: str) -> dict[tuple[str, str], dict[int, str]]:
        """(filter, level) -> {training seed: policy file name}: every network of the profile's method points."""
        return {(f, lv): {s: self.network_file(f, lv, profile, s) for s in self.training_seeds[profile]}
                for f in self.filters for lv in self.levels}

    def commit(self) -> str:
        """The commit that last changed the plan file (``git log``), or "" outside a repository."""
        try:
            out = subprocess.run(["git", "log", "-1", "--format=%h %cs", "--", self.path.name], cwd=self.path.parent,
                                 capture_output=True, text=True, timeout=30, check=False)
        except (OSError, subprocess.SubprocessError):
            return ""
        return out.stdout.strip() if out.returncode == 0 else ""


def policy_suffix(profile: str) -> str:
    """A profile's ``policy_suffix`` (conf/profile/<profile>.yaml): where its DQN policies are found."""
    from importlib.resources import files

    import yaml

    path = files("wfmon.conf") / "profile" / f"{profile}.yaml"
    if not path.is_file():
        raise HarnessError(f"no profile {profile!r} (conf/profile/{profile}.yaml)")
    return str((yaml.safe_load(path.read_text()) or {}).get("policy_suffix", ""))


def load_plan(path: str | os.PathLike) -> Plan:
    """Read and check an analysis plan.

    Raises:
        HarnessError: the file is missing or unreadable, not YAML, or a key is missing, unknown or of the wrong
            kind (the message names the key and the file).
    """
    import yaml

    path = Path(path)
    try:
        raw = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise HarnessError(f"cannot read the analysis plan {path}: {exc.strerror or exc}") from exc
    except yaml.YAMLError as exc:
        raise HarnessError(f"{path}: not YAML ({str(exc).splitlines()[0]})") from exc
    if not isinstance(raw, dict):
        raise HarnessError(f"{path}: an analysis plan is a mapping of keys")
    reader = _Reader(path, raw)
    unknown = sorted(set(raw) - _KEYS)
    if unknown:
        raise HarnessError(f"{path}: unknown key {unknown[0]!r} (keys: {', '.join(sorted(_KEYS))})")
    primary, secondary = reader.text("profiles.primary"), reader.text("profiles.secondary")
    filters = tuple(reader.texts("filters"))
    levels = {str(k): reader.number(f"levels.{k}", minimum=0.0) for k in reader.mapping("levels")}
    seeds = {str(k): tuple(reader.count(f"networks.training_seeds.{k}[{i}]", v)
                           for i, v in enumerate(reader.list(f"networks.training_seeds.{k}")))
             for k in reader.mapping("networks.training_seeds")}
    for key, profile in (("profiles.primary", primary), ("profiles.secondary", secondary)):
        try:
            policy_suffix(profile)
        except HarnessError as exc:
            raise HarnessError(f"{path}: {key}: {exc}") from None
        if profile not in seeds:
            raise HarnessError(f"{path}: networks.training_seeds has no {profile!r} (a profile of profiles)")
    policy = reader.text("networks.policy")
    for field in ("{filter}", "{level}", "{suffix}", "{seed}"):
        if field not in policy:
            raise HarnessError(f"{path}: networks.policy must name {field} ({policy!r})")
    baselines = tuple((str(c), str(p)) for c in reader.mapping("baselines")
                      for p in reader.texts(f"baselines.{c}"))
    panels = tuple(Panel(str(name), reader.text(f"metrics.panels.{name}.column"),
                         reader.flag(f"metrics.panels.{name}.higher_is_better"))
                   for name in reader.mapping("metrics.panels"))
    if "wind_error" not in {p.name for p in panels}:
        raise HarnessError(f"{path}: metrics.panels needs a wind_error panel")
    rates = [reader.number(f"noise_claim.rates[{i}]", v, minimum=0.0)
             for i, v in enumerate(reader.list("noise_claim.rates"))]
    if len(rates) != 2:
        raise HarnessError(f"{path}: noise_claim.rates is [base, noisy], got {len(rates)} rates")
    return Plan(
        path=path, primary=primary, secondary=secondary, filters=filters, levels=levels, training_seeds=seeds,
        policy=policy, baselines=baselines, flown_over=reader.text("metrics.flown_over"), panels=panels,
        wind_primary=reader.text("metrics.wind_primary"), wind_secondary=reader.text("metrics.wind_secondary"),
        test_seeds=reader.seed_range("seeds.test"), confirmation_seeds=reader.seed_range("seeds.confirmation"),
        validation_seeds=reader.seed_range("seeds.validation"),
        alpha=reader.number("dominance.alpha", minimum=0.0, maximum=1.0),
        resamples=reader.count("bootstrap.resamples", minimum=100),
        bootstrap_seed=reader.count("bootstrap.seed"), map_column=reader.text("map_claim.column"),
        noise_rates=(rates[0], rates[1]), keeps=reader.number("noise_claim.keeps", minimum=0.0),
        target={str(k): reader.count(f"headline.target.{k}") for k in reader.mapping("headline.target")},
        informed=tuple(reader.texts("informed_by_test_rows")),
    )


class _Reader:
    """Typed reads of a plan's dotted keys, each failure one line naming the key and the file."""

    def __init__(self, path: Path, raw: dict):
        self.path, self.raw = path, raw

    def get(self, key: str) -> Any:
        node: Any = self.raw
        for part in key.split("."):
            if not isinstance(node, dict) or part not in node:
                raise HarnessError(f"{self.path}: missing key {key}")
            node = node[part]
        return node

    def fail(self, key: str, what: str, value: Any) -> HarnessError:
        return HarnessError(f"{self.path}: {key} must be {what}, got {value!r}")

    def typed(self, key: str, ok, what: str) -> Any:
        """The value at ``key`` if ``ok(value)``, else an error saying it must be ``what``."""
        value = self.get(key)
        if not ok(value):
            raise self.fail(key, what, value)
        return value

    def text(self, key: str) -> str:
        return self.typed(key, lambda v: isinstance(v, str) and bool(v), "a non-empty string")

    def flag(self, key: str) -> bool:
        return self.typed(key, lambda v: isinstance(v, bool), "true or false")

    def mapping(self, key: str) -> dict:
        return self.typed(key, lambda v: isinstance(v, dict) and bool(v), "a non-empty mapping")

    def list(self, key: str) -> list:
        return self.typed(key, lambda v: isinstance(v, list) and bool(v), "a non-empty list")

    def texts(self, key: str) -> list[str]:
        values = self.list(key)
        if not all(isinstance(v, str) and v for v in values):
            raise self.fail(key, "a list of strings", values)
        return values

    def number(self, key: str, value: Any = None, minimum: float | None = None, maximum: float | None = None
               ) -> float:
        value = self.get(key) if value is None else value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or value != value:
            raise self.fail(key, "a number", value)
        if (minimum is not None and value < minimum) or (maximum is not None and value > maximum):
            bounds = f"in [{minimum}, {maximum}]" if maximum is not None else f">= {minimum}"
            raise self.fail(key, f"a number {bounds}", value)
        return float(value)

    def count(self, key: str, value: Any = None, minimum: int = 0) -> int:
        value = self.get(key) if value is None else value
        if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
            raise self.fail(key, f"an integer >= {minimum}", value)
        return value

    def seed_range(self, key: str) -> range:
        value = self.list(key)
        if len(value) != 2:
            raise self.fail(key, "[first, last]", value)
        first, last = (self.count(f"{key}[{i}]", v) for i, v in enumerate(value))
        if last < first:
            raise self.fail(key, "[first, last] with last >= first", value)
        return range(first, last + 1)
