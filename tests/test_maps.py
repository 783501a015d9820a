"""Bigger, non-square and real maps: a fuel map from a .npy array or a GeoTIFF, every controller and both filters
on a non-square grid, and one-line errors for a bad map."""

from pathlib import Path

import numpy as np
import pytest

from wfmon.belief import ParticleFilter, PFParams
from wfmon.compose.build import make_controller_for, make_env, make_filters_for
from wfmon.compose.config import load_config
from wfmon.sim.fire import Fire, FireParams, load_fuel_map
from wfmon.task.episode import run_episode

MAPS = Path(__file__).resolve().parent.parent / "examples" / "maps"
VALLEY = [f"hydra.searchpath=[file://{MAPS / 'conf'}]", "fire=valley", f"fire.fuel_map={MAPS / 'valley.npy'}"]


def test_the_fire_burns_the_fuel_map_and_never_a_cell_without_fuel():
    fuel = np.full((30, 50), 6, dtype=np.int8)
    fuel[:, 30] = 0  # a firebreak east of the start block
    fuel[15, 25] = 0  # one cell of the start block has nothing to burn
    params = FireParams(size=30, width=50, pre_steps=0, fuel_max=20)
    fire = Fire.sample(params, np.random.default_rng(0), wind=(0.8, 0.0), fuel=fuel)
    assert fire.burning.shape == (1, 30, 50) and np.array_equal(fire.initial_fuel[0], fuel)
    assert not fire.burning[0, 15, 25] and fire.burning[0][params.start_cells].sum() == 24
    for _ in range(60):
        fire.step(np.random.default_rng(1))
    assert not fire.burned()[0][fuel == 0].any()  # the break and the cell without fuel never burn
    assert fire.burned()[0][:, 26:30].any()  # the fire reached the break


def test_a_fuel_map_is_part_of_the_config_hash_by_its_bytes(tmp_path):
    from wfmon.compose.config import compose_config
    from wfmon.jobs.identity import config_hash

    np.save(tmp_path / "m.npy", np.full((100, 100), 5, dtype=np.int8))
    raw = compose_config([f"fire.fuel_map={tmp_path / 'm.npy'}"])
    before = config_hash(raw)
    np.save(tmp_path / "m.npy", np.full((100, 100), 6, dtype=np.int8))  # the same path, another map
    assert config_hash(raw) != before and before != config_hash(compose_config([]))


def test_a_geotiff_reads_as_the_same_map_as_its_npy():
    pytest.importorskip("rasterio")
    assert np.array_equal(load_fuel_map(str(MAPS / "valley.tif"), 20), load_fuel_map(str(MAPS / "valley.npy"), 20))


def test_the_particle_filter_knows_the_fuel_map():
    params = FireParams(size=120, width=160, fuel_min=1, fuel_max=20, fuel_map=str(MAPS / "valley.npy"))
    pf = ParticleFilter(PFParams(particles=4, resample_every=1000), params)
    pf.reset(np.random.default_rng(0))
    known = params.initial_fuel()
    assert np.array_equal(pf.fuel[0].argmax(-1)[known == 0], known[known == 0])  # no fuel, for certain
    assert pf.b.shape == (4, 120, 160) and (pf.b[:, known == 0] == 0).all()


FAST_PAIRS = {("receding_horizon", "pf"), ("dqn", "ekf")}  # the rest of the product runs with the slow tests


@pytest.mark.parametrize("controller, filt", [
    pytest.param(c, f, marks=() if (c, f) in FAST_PAIRS else pytest.mark.slow)
    for c in ("random", "heuristic", "receding_horizon", "receding_horizon_reward", "dqn") for f in ("ekf", "pf")])
def test_every_controller_and_filter_flies_the_non_square_valley(controller, filt):
    _, cfg = load_config([*VALLEY, f"controller={controller}", f"filter={filt}", "penalty=high", "time_limit_s=6",
                          "aircraft.count=3"])
    env, filters = make_env(cfg), make_filters_for(cfg)
    metrics = run_episode(env, make_controller_for(cfg), 0, filters, cfg.reward, cfg.penalty)
    assert env.burning.shape == (120, 160) and filters.belief.belief().shape == (120, 160)
    assert metrics.fire_cells_observed > 0 and np.isfinite(metrics.belief_map_error)


@pytest.mark.slow
def test_the_envs_fly_a_non_square_grid():
    from wfmon.envs import WildfireParallelEnv

    env = WildfireParallelEnv(filter="pf", overrides=[*VALLEY, "time_limit_s=3"], render_mode="rgb_array")
    obs, _ = env.reset(seed=1)
    assert all(env.observation_space(a).contains(obs[a]) for a in env.agents)
    rgb = env.render()
    assert rgb.shape == (120, 160, 3)
    bare = load_fuel_map(str(MAPS / "valley.npy"), 20) == 0  # river, road, outcrop: grey, not "burnt out"
    assert (rgb[::-1][bare] == 187).all(-1).mean() > 0.95  # but the few cells the aircraft are drawn on


@pytest.mark.parametrize("make, message", [
    (lambda d: np.save(d / "m.npy", np.full((100, 80), 5.0)), "is 100 x 80 cells but the grid is 100 x 100: set "
                                                              "fire.size=100 fire.width=80"),
    (lambda d: np.save(d / "m.npy", np.where(np.eye(100) > 0, np.nan, 5.0)), "has NaN or infinite fuel (first at "
                                                                            "row 0, col 0)"),
    (lambda d: np.save(d / "m.npy", np.full((100, 100), 21)), "has fuel from 21 to 21: it must be in [0, "
                                                             "fire.fuel_max=20]"),
    (lambda d: np.save(d / "m.npy", np.full((100, 100), -1)), "it must be in [0, fire.fuel_max=20]"),
    (lambda d: np.save(d / "m.npy", np.full((100, 100), 2.5)), "has fractional fuel"),
    (lambda d: np.save(d / "m.npy", np.zeros((2, 100, 100))), "has shape (2, 100, 100): it must be 2-D"),
    (lambda d: (d / "m.npy").write_bytes(b"not an array"), "not a NumPy .npy array"),
    (lambda d: None, "no such file"),
])
def test_a_bad_fuel_map_is_one_line_naming_the_key_and_file(cli, tmp_path, make, message):
    make(tmp_path)
    run = cli("evaluate", f"fire.fuel_map={tmp_path / 'm.npy'}", "seeds=1", f"evaluate.dir={tmp_path / 'out'}")
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert f"fire.fuel_map={tmp_path / 'm.npy'}" in run.stderr and message in run.stderr, run.stderr
    assert not (tmp_path / "out").exists()


def test_a_bad_grid_shape_is_one_line(cli):
    run = cli("evaluate", "fire.width=3", "seeds=1")
    assert run.returncode == 2 and "fire.width=3 must be 0 (square) or >= 5" in run.stderr
    run = cli("evaluate", "fire.size=8", "fire.width=100", "fire.start_block=9", "seeds=1")
    assert run.returncode == 2 and "start_block=9 is larger than the grid (8 x 100 cells)" in run.stderr


def test_a_uniform_wind_field_is_the_same_fire_as_that_much_more_drawn_wind(tmp_path):
    """Each cell's kernel is built from the drawn wind plus the field there, in the same arithmetic."""
    np.save(tmp_path / "east.npy", np.broadcast_to([0.3, -0.1], (40, 60, 2)))
    plain = FireParams(size=40, width=60)
    windy = FireParams(size=40, width=60, wind_field=str(tmp_path / "east.npy"))
    for seed in range(3):
        a = Fire.sample(plain, np.random.default_rng(seed), wind=np.array([0.2, 0.4]) + np.array([0.3, -0.1]))
        b = Fire.sample(windy, np.random.default_rng(seed), wind=(0.2, 0.4))
        for _ in range(40):
            a.step(np.random.default_rng(seed + 10))
            b.step(np.random.default_rng(seed + 10))
        assert np.array_equal(a.burning, b.burning) and np.array_equal(a.fuel, b.fuel)
        assert np.allclose(b.wind, [[0.2, 0.4]])  # what the particle filter's estimate is scored against


def test_a_wind_field_function_of_position_pushes_the_fire_where_it_blows(tmp_path):
    import sys

    sys.path.insert(0, str(MAPS))
    try:
        from make_valley import valley_wind

        params = FireParams(size=120, width=160, fuel_max=20, wind_max=0.0, fuel_map=str(MAPS / "valley.npy"),
                            wind_field="make_valley.valley_wind")
        rows, cols = np.indices(params.shape)
        expected = np.stack(valley_wind((cols + 0.5) * 10.0, (rows + 0.5) * 10.0), -1)
        assert np.array_equal(params.wind(), expected)
        # the committed file is that function's output, to the last bits a CPU's vector sin and exp may differ in
        np.testing.assert_allclose(np.load(MAPS / "valley_wind.npy"), expected, rtol=0, atol=1e-15)
        fire = Fire.sample(params, np.random.default_rng(0))
        for _ in range(40):
            fire.step(np.random.default_rng(1))
        burned = np.argwhere(fire.burned()[0])
        centre = params.shape[1] // 2
        assert (burned[:, 1] > centre).sum() > 1.5 * (burned[:, 1] < centre).sum()  # downwind: east
    finally:
        sys.path.remove(str(MAPS))


@pytest.mark.parametrize("make, spec, message", [
    (lambda d: np.save(d / "w.npy", np.zeros((100, 100))), "w.npy", "has shape (100, 100); the grid needs (100, "
                                                                   "100, 2)"),
    (lambda d: np.save(d / "w.npy", np.full((100, 100, 2), np.nan)), "w.npy", "has NaN or infinite wind (first "
                                                                            "at row 0, col 0)"),
    (lambda d: np.save(d / "w.npy", np.full((100, 100, 2), 12.0)), "w.npy", "reaches 12: with wind_max=0.8 the "
                                                                          "wind passes (kernel_norm - 1) / 2"),
    (lambda d: None, "no_such_module.wind", "neither a .npy file nor an importable function"),
    (lambda d: None, "w.npy", "no such file"),
])
def test_a_bad_wind_field_is_one_line(cli, tmp_path, make, spec, message):
    make(tmp_path)
    spec = str(tmp_path / spec) if spec.endswith(".npy") else spec
    run = cli("evaluate", f"fire.wind_field={spec}", "seeds=1", f"evaluate.dir={tmp_path / 'out'}")
    assert run.returncode == 2 and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert f"fire.wind_field={spec}" in run.stderr and message in run.stderr, run.stderr
