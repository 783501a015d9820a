"""What identifies a run stays what it was: every committed record gives its config hash again, and every committed
policy's training config its fingerprint, under today's key roles (wfmon.jobs.identity)."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch
import yaml
from omegaconf import OmegaConf

from wfmon.compose.config import load_config
from wfmon.jobs.identity import config_hash, fingerprint, training_config

ROOT = Path(__file__).resolve().parents[1]

BEFORE_ITS_KEYS = {"dqn_ekf_off_paper_reward.pt"}
"""A finished run trained before ``reward_ekf``, ``pf.cap_accuracy``, ``dqn.ever_source`` and ``train.init_policy``
existed: its stored config lacks them, so no fingerprint of today's config can equal its own (it never resumes)."""


def newest_records() -> list[tuple[Path, dict]]:
    """Each job folder's newest config record (the current hash), but those of out-of-tree plug-ins, which need
    their search path and module path to compose."""
    out = []
    for configs in sorted((ROOT / "results").rglob("configs")):
        records = [yaml.safe_load(p.read_text()) for p in configs.glob("*.yaml")]
        records = [r for r in records if isinstance(r, dict) and "overrides" in r]
        if records:
            newest = max(records, key=lambda r: str(r.get("created")))
            if not any(o.startswith("hydra.searchpath") for o in newest["overrides"]):
                out.append((configs.parent, newest))
    return out


@pytest.mark.slow  # some 180 configs composed
def test_every_committed_job_gives_its_config_hash_again(monkeypatch):
    monkeypatch.chdir(ROOT)  # the records' policy paths are relative to the repository
    records = newest_records()
    assert len(records) > 100
    wrong = [f"{folder.relative_to(ROOT)}: {r['config_hash']} now {config_hash(load_config(r['overrides'])[0])}"
             for folder, r in records if config_hash(load_config(r["overrides"])[0]) != r["config_hash"]]
    assert not wrong, "config hashes changed:\n" + "\n".join(wrong)


@pytest.mark.slow
def test_every_committed_policy_gives_its_training_fingerprint_again():
    base, _ = load_config([])
    policies = sorted((ROOT / "results" / "policies").glob("*.pt"))
    assert len(policies) > 40
    wrong = []
    for path in policies:
        stored = torch.load(path, weights_only=False, map_location="cpu")["meta"]["config"]
        again = training_config(OmegaConf.merge(base, OmegaConf.create(stored)))
        if path.name not in BEFORE_ITS_KEYS and fingerprint(again) != fingerprint(stored):
            wrong.append(path.name)
    assert not wrong, "training fingerprints changed: " + ", ".join(wrong)
