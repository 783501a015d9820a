"""The faster code paths compute what the slower ones did: network, trainer threads, particle filter, fire."""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import io
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from wfmon.app.verify import ROUNDING
from wfmon.belief import ParticleFilter, PFParams
from wfmon.bench.baseline_trainer import BaselineTrainer, relu_then_pool
from wfmon.bench.suite import _trainer, numpy_fire_step, numpy_ignition_probability
from wfmon.control.dqn import QNetwork
from wfmon.control.features import DQNParams
from wfmon.learn.params import TrainParams
from wfmon.sim.fire import Fire, FireParams, ignition_probability
from wfmon.sim.world import WildfireEnv

DATA = Path(__file__).parent / "data"


def test_pooling_before_an_in_place_relu_is_the_same_function_and_gradient():
    torch.manual_seed(0)
    fast = QNetwork(DQNParams())
    slow = relu_then_pool(copy.deepcopy(fast))
    assert {m.inplace for m in fast.modules() if isinstance(m, torch.nn.ReLU)} == {True}
    assert {m.inplace for m in slow.modules() if isinstance(m, torch.nn.ReLU)} == {False}
    images = torch.randint(0, 256, (8, 3, 50, 50), dtype=torch.uint8)
    images[:4, :, :20] = 0  # outside the grid: ties in the pooling
    scalars = torch.rand(8, 5)
    out_fast, out_slow = fast(images, scalars), slow(images, scalars)
    assert torch.equal(out_fast, out_slow)
    out_fast.sum().backward()
    out_slow.sum().backward()
    for (name, a), b in zip(fast.named_parameters(), slow.parameters()):
        assert torch.equal(a.grad, b.grad), name


def _weights_digest(threads: int, cls=None) -> str:
    trainer = _trainer(480, 0, cls=cls) if cls else _trainer(480, 0)
    trainer.params = dataclasses.replace(trainer.params, threads=threads)
    trainer.run()
    buffer = io.BytesIO()
    torch.save(trainer.learner.q.state_dict(), buffer)
    return hashlib.sha256(buffer.getvalue()).hexdigest()


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_a_training_is_the_same_on_one_thread_or_two():
    """Each batch is cut into fixed parts summed in a fixed order: the thread count cannot change the result."""
    assert _weights_digest(1) == _weights_digest(2)


def test_the_baseline_trainer_still_trains_as_before():
    trainer = _trainer(160, 0, cls=BaselineTrainer)
    result = trainer.run()
    assert result.updates == 15 and np.isfinite(trainer.losses).all()  # none before the batch fills
    assert isinstance(trainer.learner.q.image[1], torch.nn.ReLU)  # the old order, put back


@pytest.mark.slow
def test_the_baseline_loop_runs_a_whole_training_from_the_command_line(tmp_path, capsys):
    """``python -m wfmon.bench.baseline_trainer`` trains from ``wfmon train``'s config and writes its policy."""
    from wfmon.bench import baseline_trainer

    baseline_trainer.main(["train.name=old", "train.samples=96", "train.learning_starts=64", "time_limit_s=5",
                           f"train.run_dir={tmp_path / 'runs'}", f"train.policy_dir={tmp_path}"])
    assert "96 samples, 5 updates" in capsys.readouterr().out
    assert (tmp_path / "old.pt").exists() and (tmp_path / "runs" / "old" / "curve.csv").exists()
    bad = subprocess.run([sys.executable, "-m", "wfmon.bench.baseline_trainer", "train.bogus=1"], capture_output=True,
                         text=True, timeout=120)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "bogus" in bad.stderr


def test_a_checkpoint_written_beside_the_training_holds_the_state_of_its_sample(tmp_path):
    trainer = _trainer(320, 0)
    trainer.run()
    trainer.checkpointer.run_dir = tmp_path / "run"
    trainer.save_checkpoint(wait=True)
    inline = torch.load(trainer.checkpoint_path, weights_only=True)
    trainer.save_checkpoint(wait=False)
    for p in trainer.learner.q.parameters():  # what the next updates would do to the live weights
        p.data.add_(1.0)
    trainer.replay.images[:] = 7
    trainer.wait_for_checkpoint()
    beside = torch.load(trainer.checkpoint_path, weights_only=True)
    assert inline.keys() == beside.keys()
    for key in ("q", "target", "actor"):
        assert all(torch.equal(inline[key][k], beside[key][k]) for k in inline[key])
    assert torch.equal(inline["replay"]["images"], beside["replay"]["images"])
    assert inline["samples"] == beside["samples"] == 320 and inline["rng"] == beside["rng"]


def test_a_failed_checkpoint_write_is_raised_at_the_next_wait(tmp_path):
    trainer = _trainer(1, 0)
    (tmp_path / "a_file").write_text("")
    trainer.checkpointer.run_dir = tmp_path / "a_file" / "run"  # cannot be made
    trainer.save_checkpoint(wait=False)
    with pytest.raises(OSError):
        trainer.wait_for_checkpoint()


def test_train_device_must_exist():
    with pytest.raises(ValueError, match="device='tpu'"):
        TrainParams(device="tpu")
    if not torch.cuda.is_available():
        with pytest.raises(ValueError, match="no CUDA GPU"):
            TrainParams(device="cuda")


def _pf_run(seed: int, steps: int = 60) -> tuple[np.ndarray, np.ndarray]:
    env = WildfireEnv()
    obs = env.reset(seed)
    pf = ParticleFilter(PFParams(), FireParams())
    pf.reset(np.random.default_rng(seed + 100))
    rng = np.random.default_rng(seed)
    probs, winds = [], []
    for t in range(steps):
        pf.update(obs)
        pf.predict()  # resamples every 20 steps
        obs, _ = env.step(rng.integers(0, 2, 2))
        if t % 20 == 19:
            probs.append(pf.burn_probability())
            winds.append(pf.wind_estimate())
    return np.array(probs), np.array(winds)


def test_the_particle_filter_gives_the_maps_and_winds_it_gave_before():
    """tests/data/pf_reference.npz: 60 steps of two seeds. The filter that copied its arrays at each resampling
    and propagated its particles one after the other wrote the first one; today's remaps rows and runs them side
    by side, and gave it bit for bit. It was rewritten once, deliberately, when resampling began to wait for
    evidence (none in the pre-steps): a change to these numbers must be one too. On another machine the same
    code gives it to rounding (``wfmon.app.verify.ROUNDING``, relative; 2026-12-17, an AMD EPYC with NumPy
    2.4.6 and numba 0.68.1: 2,500 of 30,000 probabilities one or two units in the last place away, at most 5e-16
    relative)."""
    reference = np.load(DATA / "pf_reference.npz")
    for seed in (0, 1):
        probs, winds = _pf_run(seed)
        np.testing.assert_allclose(probs, reference[f"prob{seed}"], rtol=ROUNDING, atol=0)
        np.testing.assert_allclose(winds, reference[f"wind{seed}"], rtol=ROUNDING, atol=0)


def test_resampling_keeps_one_row_per_particle():
    pf = ParticleFilter(PFParams(particles=8), FireParams())
    pf.reset(np.random.default_rng(0))
    pf.loglik[:] = [0, -50, -50, -50, -50, -50, -50, -50]  # particle 0 takes every draw
    before = pf.b[pf._slot[0]].copy()
    pf.resample()
    assert sorted(pf._slot.tolist()) == list(range(8))  # a permutation: no row shared
    for row in pf._slot:
        np.testing.assert_array_equal(pf.b[row], before)


def test_the_numpy_fire_reference_follows_eq2():
    rng = np.random.default_rng(3)
    fire = Fire.sample(FireParams(), rng, batch=3)
    np.testing.assert_allclose(numpy_ignition_probability(fire.burning, fire.kernel),
                               ignition_probability(fire.burning, fire.kernel), rtol=0, atol=1e-12)
    fuel, burning = fire.fuel.copy(), fire.burning.copy()
    numpy_fire_step(fire, rng)
    assert (fire.fuel[burning] == np.maximum(fuel[burning] - 1, 0)).all()  # Eq. 1
    assert not (fire.burning & (fire.fuel == 0)).any()
    assert (fire.burning & ~burning).any()  # the fire spreads
