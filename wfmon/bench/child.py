"""The child side of ``wfmon bench``'s trainings and peak-memory runs: ``python -m wfmon.bench.child JSON``.

Each job runs in a fresh process and prints its numbers as one JSON line. A
particle-filter episode imports only what an episode needs (no torch, no
plotting), so its peak memory is the episode's and Python's own.
"""

from __future__ import annotations

import json
import resource
import shutil
import sys
import time
from pathlib import Path


def peak_rss_mb() -> float:
    """This process's peak resident memory since it started its program, MB.

    ``VmHWM`` where Linux has it: ``getrusage``'s maximum survives ``exec``, so a child started from a
    large parent would report the parent's size.
    """
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return peak / 2**20 if sys.platform == "darwin" else peak / 1024


def pf_episode(size: int) -> dict:
    """One random episode at grid ``size`` with the PF as belief (and the reward's EKF): peak RSS, MB."""
    start = peak_rss_mb()
    from wfmon.belief import EKFParams, FilterChoice, FilterKind, PFParams, make_filters
    from wfmon.control.random import RandomController
    from wfmon.runtime import configure
    from wfmon.sim.camera import CameraParams
    from wfmon.sim.fire import FireParams
    from wfmon.sim.world import WildfireEnv
    from wfmon.task.episode import run_episode
    from wfmon.task.reward import PenaltyParams, RewardParams

    configure()
    fire = FireParams(size=size)
    env = WildfireEnv(fire)
    filters = make_filters(FilterChoice(FilterKind.pf, passive_pf=False), EKFParams(), PFParams(), fire,
                           EKFParams.reference(), error_rate=CameraParams().error_rate)
    imported = peak_rss_mb()
    run_episode(env, RandomController(), 0, filters, RewardParams(), PenaltyParams())
    pf = filters.particles()
    return {"peak_mb": peak_rss_mb(), "start_mb": start,
            "imported_mb": imported, "state_mb": (pf.b.nbytes + pf.fuel.nbytes) / 2**20,
            "torch_loaded": "torch" in sys.modules}


def train(job: dict) -> dict:
    """A short training from sample 0 with learning throughout: time per sample, and the threads it took."""
    from wfmon.belief import FilterKind
    from wfmon.bench.suite import NETWORKS, _trainer
    from wfmon.learn.trainer import Trainer

    trainer_cls: type[Trainer] = Trainer
    if job["baseline"]:
        from wfmon.bench.baseline_trainer import BaselineTrainer as trainer_cls
    else:
        from wfmon.runtime import tune_allocator

        tune_allocator()
    trainer = _trainer(job["samples"], 0, FilterKind(job["filter"]), NETWORKS[job["network"]], trainer_cls,
                       threads=job["threads"])
    if job.get("start_at"):
        time.sleep(max(0.0, job["start_at"] - time.time()))
    start = time.perf_counter()
    trainer.run()
    per = (time.perf_counter() - start) * 1e6 / job["samples"]
    shutil.rmtree(trainer.checkpointer.run_dir, ignore_errors=True)
    return {"per_sample_us": per, "threads": trainer.workers}


def main(job: dict) -> dict:
    if job["job"] == "pf_episode":
        return pf_episode(job["size"])
    return train(job)


if __name__ == "__main__":
    print(json.dumps(main(json.loads(sys.argv[1]))))
