"""The memory guard: the estimate follows the config and the measured arrays; too big a config fails in one line."""

import tracemalloc

import pytest

from wfmon.belief import EKFBelief
from wfmon.compose.build import make_controller_for, make_env, make_filters_for
from wfmon.compose.config import ConfigError, load_config
from wfmon.compose.resources import (
    LIMIT_ENV,
    _cgroup_available,
    _meminfo_available,
    available_memory_bytes,
    estimate,
    estimate_memory_bytes,
)
from wfmon.task.episode import Trace, run_episode

GIB = 2**30


@pytest.fixture
def limit(monkeypatch):
    """Set the memory available (bytes), so that a test does not depend on the machine's."""
    return lambda n: monkeypatch.setenv(LIMIT_ENV, str(n))


def memory(*overrides: str) -> int:
    return estimate_memory_bytes(load_config(list(overrides))[1])


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_the_estimate_grows_with_the_grid_the_particles_the_time_limit_and_the_workers(limit):
    limit(10**15)  # nothing refused: only the estimates are compared
    sizes = [memory("filter=pf", f"fire.size={s}") for s in (100, 200, 400)]
    assert sizes[0] < sizes[1] < sizes[2]
    particles = [memory("filter=pf", f"pf.particles={p}") for p in (10, 40, 80)]
    assert particles[0] < particles[1] < particles[2]
    assert memory("time_limit_s=300") < memory("time_limit_s=3000")
    assert memory("evaluate.n_jobs=4") == 2 * memory("evaluate.n_jobs=2")
    # The particle filter dominates: without the passive one an EKF episode needs far less grid.
    _, with_pf = load_config(["fire.size=400"])
    _, without = load_config(["fire.size=400", "filter.passive_pf=false"])
    assert estimate(without).grid * 20 < estimate(with_pf).grid


def test_the_default_config_fits_in_a_few_hundred_mb_per_worker(limit):
    _, cfg = load_config([])  # the machine's own memory
    assert 200 * 2**20 < estimate(cfg).per_worker < 700 * 2**20
    limit(2 * GIB)
    load_config([])
    load_config(["filter=pf", "profile=reference"])


@pytest.mark.parametrize("override, keys", [
    ("fire.size=5000", ["fire.size=5000", "pf.particles=40"]),
    ("time_limit_s=1e9", ["time_limit_s="]),
    ("pf.particles=100000", ["pf.particles=100000"]),
    ("evaluate.n_jobs=200", ["evaluate.n_jobs=200"]),
])
def test_too_big_a_config_is_refused_in_one_line_naming_its_keys(limit, override, keys):
    limit(32 * GIB)
    with pytest.raises(ConfigError) as err:
        load_config([override])
    message = str(err.value)
    assert all(k in message for k in keys) and "\n" not in message
    assert "per worker x 2 workers (evaluate.n_jobs)" in message or "x 200 workers" in message
    assert message.endswith("more than the 32.0 GiB available ($WFMON_MEMORY_LIMIT_BYTES)")


def test_fire_size_5000_is_refused_on_this_machine_too():
    """The issue's case, against the memory this machine reports: about 100 GiB per worker."""
    needs = r"^fire\.size=5000, pf\.particles=40: needs about \d\d\d?\.\d GiB per worker"
    with pytest.raises(ConfigError, match=needs):
        load_config(["fire.size=5000"])


def test_the_limit_variable_lowers_the_limit(limit):
    load_config([])
    limit(100 * 2**20)
    with pytest.raises(ConfigError, match=r"evaluate\.n_jobs=2: .* more than the 0\.1 GiB available"):
        load_config([])
    limit("lots")
    with pytest.raises(ConfigError, match=f"^{LIMIT_ENV}='lots' must be a whole number of bytes$"):
        load_config([])


def test_an_absurd_grid_is_refused_not_overflowed(limit):
    limit(32 * GIB)
    for override in ["fire.size=1000000", f"fire.size={10**40}", "time_limit_s=1.7e308"]:
        with pytest.raises(ConfigError, match=r"e\+\d+ GiB per worker"):
            load_config([override])
    limit(10**200)
    _, cfg = load_config(["fire.size=1000000"])  # allowed by the limit: the estimate is an exact integer
    per_cell = estimate(cfg).grid // 10**12
    assert estimate(cfg).grid == per_cell * 10**12 and 4000 < per_cell < 5000


@pytest.mark.parametrize("env_filter", ["pf", "ekf"])
def test_the_estimate_covers_the_measured_arrays_of_an_episode(env_filter):
    """tracemalloc sees numpy's buffers: the grid and decision parts hold a real episode's peak, within 15 %."""
    _, cfg = load_config([f"filter={env_filter}", "fire.size=150", "time_limit_s=30"])
    trace = Trace()  # compile, and import what the trace's frame needs, outside the count
    run_episode(make_env(cfg), make_controller_for(cfg), 1, make_filters_for(cfg), on_decision=trace.record)
    trace.to_frame()
    tracemalloc.start()
    try:
        env, filters, trace = make_env(cfg), make_filters_for(cfg), Trace()
        run_episode(env, make_controller_for(cfg), 0, filters, cfg.reward, cfg.penalty, trace.record)
        trace.to_frame()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    est = estimate(cfg)
    assert peak <= est.grid + est.decisions <= 1.15 * peak


@pytest.mark.parametrize("overrides", [["filter=ekf"], ["filter=ekf", "ekf@reward_ekf=reference"], ["filter=pf"],
                                       ["filter=none"], ["filter=none", "filter.passive_pf=false"]])
def test_the_estimate_counts_the_ekfs_an_episode_builds(overrides):
    """The estimate's EKF count is the number of distinct EKFs :func:`make_filters_for` builds for the config."""
    _, cfg = load_config(overrides)
    built = [f for f in make_filters_for(cfg).all() if isinstance(f, EKFBelief)]
    assert cfg.filter.ekf_count(cfg.ekf, cfg.reward_ekf) == len(built)


def test_available_memory_reads_meminfo_and_a_cgroup_limit(tmp_path, monkeypatch):
    meminfo = tmp_path / "meminfo"
    meminfo.write_text("MemTotal:       16000000 kB\nMemFree:  1000 kB\nMemAvailable:   8000000 kB\n")
    assert _meminfo_available(meminfo) == 8000000 * 1024
    assert _meminfo_available(tmp_path / "missing") is None
    cgroup = tmp_path / "cgroup"
    cgroup.mkdir()
    (cgroup / "memory.max").write_text("4294967296\n")
    (cgroup / "memory.current").write_text("1073741824\n")
    (cgroup / "memory.stat").write_text("anon 500000000\ninactive_file 73741824\n")
    assert _cgroup_available(cgroup) == 4294967296 - 1073741824 + 73741824
    (cgroup / "memory.max").write_text("max\n")
    assert _cgroup_available(cgroup) is None
    monkeypatch.delenv(LIMIT_ENV, raising=False)
    assert 0 < available_memory_bytes() < 2**50  # this machine's
