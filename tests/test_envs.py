"""The RL interfaces: Gymnasium's and PettingZoo's own checkers, seeding, the CLI's core, and SB3 training."""

import gymnasium as gym
import numpy as np
import pytest
import torch
from gymnasium.utils.env_checker import check_env
from pettingzoo.test import parallel_api_test, parallel_seed_test

from wfmon.belief import FilterChoice, make_filters
from wfmon.compose.build import make_controller_for, make_env
from wfmon.compose.config import ConfigError, load_config
from wfmon.envs import ENV_ID, WildfireParallelEnv, WildfireSurveillanceEnv, parallel_env
from wfmon.task.episode import run_episode

SHORT = ["time_limit_s=8"]  # 16 decisions


def test_gymnasium_env_passes_check_env():
    # Through gymnasium.make, so that the checker also renders with each of the spec's render modes.
    check_env(gym.make(ENV_ID, overrides=SHORT).unwrapped, skip_render_check=False)


def test_gymnasium_env_is_registered_and_renders():
    env = gym.make(ENV_ID, filter="pf", penalty="low", overrides=SHORT, render_mode="rgb_array")
    assert env.spec.id == ENV_ID
    env.reset(seed=1)
    frame = env.render()
    assert frame.shape == (100, 100, 3) and frame.dtype == np.uint8
    assert (frame == 255).all(-1).any()  # the aircraft are drawn
    # The module:id form imports wfmon.envs itself.
    assert gym.make(f"wfmon.envs:{ENV_ID}", overrides=SHORT).unwrapped.core.cfg.filter.kind == "ekf"


@pytest.mark.parametrize("filter", ["ekf", "pf"])
def test_parallel_env_passes_parallel_api_test(filter):
    parallel_api_test(parallel_env(filter=filter, penalty="high", overrides=SHORT), num_cycles=100)


def test_parallel_env_passes_seed_test():
    parallel_seed_test(lambda: WildfireParallelEnv(filter="pf", overrides=SHORT))


def nan_paths(value, path: str = "") -> list[str]:
    """Where NaN sits in a nest of dicts, lists and arrays (an empty list: nowhere)."""
    if isinstance(value, dict):
        return [p for k, v in value.items() for p in nan_paths(v, f"{path}.{k}")]
    if isinstance(value, (list, tuple)):
        return [p for i, v in enumerate(value) for p in nan_paths(v, f"{path}[{i}]")]
    return [path] if np.isnan(np.asarray(value, dtype=float)).any() else []


@pytest.mark.parametrize("env_filter", ["ekf", "pf"])
def test_infos_hold_no_nan_and_leave_out_unmeasured_metrics(env_filter):
    """A metric the episode cannot measure is absent from the infos: NaN would make equal infos unequal."""
    env = WildfireParallelEnv(filter=env_filter, overrides=SHORT)
    _, infos = env.reset(seed=3)
    all_infos = [infos]
    while env.agents:
        *_, infos = env.step({a: 0 for a in env.agents})
        all_infos.append(infos)
    assert nan_paths(all_infos) == []
    metrics = infos["aircraft_0"]["metrics"]
    assert "passive_map_error" not in metrics and "belief_map_error" in metrics  # no passive PF in the env
    assert ("wind_error" in metrics) == (env_filter == "pf")  # only a particle filter estimates the wind
    single = WildfireSurveillanceEnv(filter=env_filter, overrides=SHORT)
    single.reset(seed=3)
    done = False
    while not done:
        *_, terminated, truncated, info = single.step(0)
        done = terminated or truncated
    assert nan_paths(info) == [] and "metrics" in info


@pytest.mark.parametrize("count", [pytest.param(1, marks=pytest.mark.slow), 3, pytest.param(8, marks=pytest.mark.slow)])
def test_agents_follow_the_aircraft_count_and_end_together(count):
    env = WildfireParallelEnv(filter="pf", overrides=[*SHORT, f"aircraft.count={count}"])
    obs, infos = env.reset(seed=0)
    assert env.agents == [f"aircraft_{i}" for i in range(count)] and set(obs) == set(env.agents)
    assert all(env.observation_space(a).contains(obs[a]) for a in env.agents)
    steps = 0
    while env.agents:
        _, rewards, terminated, truncated, infos = env.step({a: 1 for a in env.agents})
        steps += 1
    assert steps == 16 and all(truncated.values()) and not any(terminated.values())
    assert set(infos["aircraft_0"]["metrics"]) >= {"fire_cells_flown_over", "fire_cells_observed", "belief_map_error"}
    single = WildfireSurveillanceEnv(overrides=[*SHORT, f"aircraft.count={count}"])  # the others: the heuristic
    single.reset(seed=0)
    assert single.core.n_aircraft == count and single.step(1)[0]["scalars"].shape == (5,)


def heuristic_metrics(seed: int, env_filter: str):
    """The CLI's episode of the heuristic (both aircraft), with the envs' filters; its measured metrics only."""
    _, cfg = load_config([f"filter={env_filter}", "controller=heuristic", "penalty=low", *SHORT])
    filters = make_filters(FilterChoice(cfg.filter.kind, passive_pf=False), cfg.ekf, cfg.pf, cfg.fire, cfg.reward_ekf,
                           error_rate=cfg.camera.error_rate)
    metrics = run_episode(make_env(cfg), make_controller_for(cfg), seed, filters, cfg.reward, cfg.penalty).as_dict()
    return {k: v for k, v in metrics.items() if not np.isnan(v)}  # the envs leave the unmeasured ones out


@pytest.mark.parametrize("env_filter", ["ekf", "pf"])
def test_envs_step_the_clis_episode(env_filter):
    """Flying the heuristic through either env reproduces the harness's metrics of the same seed exactly."""
    expected = heuristic_metrics(5, env_filter)
    single = WildfireSurveillanceEnv(filter=env_filter, penalty="low", other="heuristic", overrides=SHORT)
    pilot = make_controller_for(single.core.cfg)
    pilot.reset(5)
    single.reset(seed=5)
    done, ret = False, 0.0
    while not done:
        _, reward, terminated, truncated, info = single.step(pilot.act(single.core.episode.context())[0])
        ret, done = ret + reward, terminated or truncated
    assert info["metrics"] == pytest.approx(expected)
    assert ret == pytest.approx(single.core.episode.returns[0])

    multi = WildfireParallelEnv(filter=env_filter, penalty="low", overrides=SHORT)
    multi.reset(seed=5)
    pilot.reset(5)
    while multi.agents:
        actions = pilot.act(multi.core.episode.context())
        _, _, _, _, infos = multi.step(dict(zip(multi.agents, actions)))
    assert infos["aircraft_1"]["metrics"] == pytest.approx(expected)


def test_reset_seeds_episodes_and_unseeded_resets_differ():
    env = WildfireSurveillanceEnv(overrides=SHORT)
    first, _ = env.reset(seed=7)
    again, info = env.reset(seed=7)
    assert info["episode_seed"] == 7 and np.array_equal(first["image"], again["image"])
    seeds = {env.reset()[1]["episode_seed"] for _ in range(3)}
    assert len(seeds) == 3 and 7 not in seeds
    env.reset(seed=7)
    assert {env.reset()[1]["episode_seed"] for _ in range(3)} == seeds  # the draws follow the seed


def test_bad_arguments_name_themselves():
    with pytest.raises(ConfigError, match="filter='none'"):
        WildfireParallelEnv(filter="none")
    with pytest.raises(ConfigError, match="camera.no_such_key"):
        WildfireSurveillanceEnv(overrides=["camera.no_such_key=1"])
    with pytest.raises(ValueError, match="other='autopilot'"):
        WildfireSurveillanceEnv(other="autopilot")
    with pytest.raises(ValueError, match="policy file not found: missing.pt"):
        WildfireSurveillanceEnv(other="dqn", other_policy="missing.pt")
    with pytest.raises(ValueError, match="render_mode='human'"):
        WildfireParallelEnv(render_mode="human")
    with pytest.raises(ConfigError, match="aircraft.count=0 must be >= 1"):
        WildfireSurveillanceEnv(overrides=["aircraft.count=0"])


def sb3_dqn(seed: int):
    """A Stable-Baselines3 DQN trained 300 steps on the Gymnasium env."""
    from stable_baselines3 import DQN

    env = gym.make(ENV_ID, overrides=["time_limit_s=30"])
    model = DQN("MultiInputPolicy", env, buffer_size=1000, learning_starts=100, batch_size=32, train_freq=4,
                target_update_interval=100, seed=seed, device="cpu")
    before = [p.detach().clone() for p in model.q_net.parameters()]
    model.learn(total_timesteps=300)
    return model, env, before


@pytest.fixture
def one_torch_thread():
    """Two torch threads may split a gradient's sums differently from run to run; one cannot."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_stable_baselines3_dqn_trains_on_the_gymnasium_env_and_repeats_with_its_seed(one_torch_thread):
    from stable_baselines3.common.env_checker import check_env as sb3_check_env

    model, env, before = sb3_dqn(seed=0)
    sb3_check_env(env.unwrapped)
    assert model.num_timesteps == 300 and model.replay_buffer.size() == 300
    assert any(not torch.equal(a, b) for a, b in zip(before, model.q_net.parameters()))  # it took gradient steps
    obs, _ = env.reset(seed=0)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(int(action))
    again, _, _ = sb3_dqn(seed=0)  # the same seed flies the same episodes and trains the same network
    first, second = model.replay_buffer, again.replay_buffer
    assert all(np.array_equal(first.observations[k], second.observations[k]) for k in first.observations)
    assert np.array_equal(first.actions, second.actions) and np.array_equal(first.rewards, second.rewards)
    assert all(torch.equal(a, b) for a, b in zip(model.q_net.parameters(), again.q_net.parameters()))
