"""Controllers: the heuristic beats random, receding horizon's descent never loses value, the reward, the DQN state."""

import numpy as np
import pytest

from wfmon.belief import EKFBelief, EKFParams, FilterSet
from wfmon.control import (
    ControllerKind,
    ControllerParams,
    DecisionContext,
    HeuristicController,
    RandomController,
    RecedingHorizonController,
    World,
    make_controller,
)
from wfmon.control.dqn import PolicyError, QNetwork
from wfmon.control.features import DQNParams, encode_states, relative_pose_scalars
from wfmon.control.receding_horizon import RecedingHorizonParams
from wfmon.sim.aircraft import AircraftParams
from wfmon.sim.camera import CameraParams, Observations
from wfmon.sim.fire import FireParams
from wfmon.sim.world import WildfireEnv
from wfmon.task.episode import run_episode
from wfmon.task.reward import BeliefTracker, PenaltyParams, RewardParams

WORLD = World(FireParams(), AircraftParams(), CameraParams())


def ekf_filters(env: WildfireEnv) -> FilterSet:
    ekf = EKFBelief(EKFParams(), env.fire_params)
    return FilterSet(belief=ekf, reward=ekf)


def observed(controller, seeds) -> list[int]:
    out = []
    for seed in seeds:
        env = WildfireEnv()
        out.append(run_episode(env, controller, seed, ekf_filters(env)).fire_cells_observed)
    return out


def test_heuristic_observes_more_fire_than_random():
    seeds = range(6)
    heuristic, random = observed(HeuristicController(WORLD), seeds), observed(RandomController(), seeds)
    assert np.mean(heuristic) > 1.1 * np.mean(random)


def test_heuristic_turns_toward_the_fire_and_keeps_its_standoff():
    belief = np.zeros((100, 100), bool)
    belief[50, 50] = True
    ctx = DecisionContext(np.array([[505.0, 205.0], [505.0, 205.0]]), np.array([0.0, np.pi]), np.zeros(2), 0.0,
                          belief, belief, np.full((100, 100), -np.inf))
    # Heading east with the fire to the north: turn left (bank up); heading west: turn right.
    assert HeuristicController(WORLD).act(ctx).tolist() == [1, 0]
    target = HeuristicController(WORLD, over_fire_penalty=1.0).targets(ctx)[0]
    assert np.linalg.norm(target - [505, 505]) == pytest.approx(120.0)


@pytest.mark.parametrize("objective", ["coverage", "reward"])
def test_receding_horizon_objective_never_decreases_across_sweeps(objective):
    env = WildfireEnv(time_limit_s=20.0)
    rh = RecedingHorizonController(WORLD, RecedingHorizonParams(restarts=3), PenaltyParams(over_fire=1.0),
                                   objective=objective)
    histories = []

    def collect(episode, actions):
        histories.extend(rh.sweep_values)
        rh.sweep_values = []

    run_episode(env, rh, 2, ekf_filters(env), on_decision=collect)
    assert len(histories) >= 2 * 3 * 2  # aircraft x restarts x re-plans
    assert any(len(h) > 2 for h in histories)
    for h in histories:
        assert np.all(np.diff(h) > 0)


def test_the_reward_objective_values_cells_by_their_chance_of_being_newly_believed_burning():
    rh = make_controller(ControllerParams(kind=ControllerKind.receding_horizon_reward), WORLD, PenaltyParams(),
                         RewardParams())
    assert rh.name == "receding_horizon_reward"
    belief = np.zeros((100, 100), bool)
    belief[50, 50] = belief[50, 51] = True
    ever = np.zeros((100, 100), bool)
    ever[50, 50] = True  # already paid for
    ctx = DecisionContext(np.zeros((2, 2)), np.zeros(2), np.zeros(2), 10.0, belief, ever,
                          np.full((100, 100), -np.inf))
    w = rh._weights(ctx).reshape(rh.params.horizon, 100, 100) / rh.params.template_stride**2
    assert np.all(w[:, 50, 50] == 0) and np.all(w[:, 50, 51] == 1)  # counted once; believed but not yet paid
    neighbour = w[:, 49, 50]
    assert 0 < neighbour[0] < neighbour[-1] < 1 and np.all(np.diff(neighbour) > 0)  # likelier as the fire steps
    assert np.all(w[:, 10, 10] == 0) and np.all(w[:, 50, 54] == 0)  # beyond the 5 x 5 spread box: nothing
    assert w[:, 50, 53].max() > 0


def test_receding_horizon_plans_are_executed_then_replanned():
    rh = RecedingHorizonController(WORLD, RecedingHorizonParams(horizon=6, execute=2, restarts=2))
    rh.reset(0)
    belief = np.zeros((100, 100), bool)
    belief[45:55, 45:55] = True
    ctx = DecisionContext(np.array([[300.0, 300.0], [700.0, 700.0]]), np.array([0.0, 1.0]), np.zeros(2), 10.0,
                          belief, belief, np.full((100, 100), -np.inf))
    first = rh.act(ctx)
    plan = rh._plans.copy()
    assert np.array_equal(first, plan[:, 0]) and np.array_equal(rh.act(ctx), plan[:, 1])
    rh.act(ctx)
    assert not np.shares_memory(plan, rh._plans)


def test_reward_counts_new_cells_proximity_and_over_fire():
    tracker = BeliefTracker(100, 10.0, RewardParams(), PenaltyParams(over_fire=2.0))
    empty = Observations(np.zeros(0, np.int64), np.zeros(0, bool), np.array([0, 0, 0]))
    tracker.reset(np.zeros((100, 100), bool), empty, 0.0)
    belief = np.zeros((100, 100), bool)
    belief[10, 10:15] = True  # five cells, seen by aircraft 0 only
    belief[80, 80] = True  # one cell under aircraft 1
    cells = np.array([10 * 100 + c for c in range(10, 15)] + [80 * 100 + 80])
    obs = Observations(cells, np.ones(6, bool), np.array([0, 5, 6]))
    pos = np.array([[105.0, 205.0], [805.0, 805.0]])  # aircraft 0 100 m from its cells, aircraft 1 on its cell
    r = tracker.step(belief, obs, pos, 0.5)
    proximity = 1.5 * np.exp(-np.hypot(700, 600) / 100)
    assert r == pytest.approx([5 - proximity, 1 - proximity - 2.0 * 1])
    again = tracker.step(belief, obs, pos, 1.0)  # nothing new the second time
    assert again == pytest.approx([-proximity, -proximity - 2.0])


def test_dqn_state_turns_with_the_aircraft():
    belief = np.zeros((100, 100), bool)
    belief[50, 70] = True  # 200 m east of (505, 505)
    ever = belief.copy()
    for heading, (forward, left) in [(0.0, (True, False)), (np.pi / 2, (False, False))]:
        ctx = DecisionContext(np.array([[505.0, 505.0]]), np.array([heading]), np.zeros(1), 0.0, belief, ever,
                              np.zeros((100, 100)))
        images, scalars = encode_states(ctx, WORLD, DQNParams())
        u, v = np.nonzero(images[0, 0])
        assert images.shape == (1, 3, 50, 50) and len(u) >= 1
        ahead = u.mean() > 25
        on_left = v.mean() > 25
        assert ahead == forward and on_left == left
        if heading:  # heading north, east is to the right
            assert not on_left and abs(u.mean() - 24.5) < 1
    assert scalars[0, 0] == 1.0  # alone


def test_the_ever_channel_comes_from_the_reward_map_or_the_controllers_own():
    belief = np.zeros((100, 100), bool)
    reward_ever, own_ever = belief.copy(), belief.copy()
    reward_ever[50, 60] = True  # 100 m ahead of (505, 505) heading east
    own_ever[60, 50] = True  # 100 m to the left
    ctx = DecisionContext(np.array([[505.0, 505.0]]), np.array([0.0]), np.zeros(1), 0.0, belief, reward_ever,
                          np.zeros((100, 100)), own_ever)
    for source, (forward, left) in [("reward", (True, False)), ("belief", (False, True))]:
        images, _ = encode_states(ctx, WORLD, DQNParams(ever_source=source))
        u, v = np.nonzero(images[0, 2])
        assert len(u) >= 1 and not images[0, 0].any()
        assert (u.mean() > 27) == forward and (v.mean() > 27) == left  # 100 m: five 20 m pixels off centre
    no_own = DecisionContext(*[getattr(ctx, f) for f in ("pos_m", "heading_rad", "bank_rad", "time_s", "belief",
                                                          "ever", "last_seen_s")])
    assert np.array_equal(encode_states(no_own, WORLD, DQNParams(ever_source="belief"))[0],
                          encode_states(ctx, WORLD, DQNParams())[0])  # without a belief filter: the reward's
    with pytest.raises(ValueError, match="ever_source=both must be one of reward, belief"):
        DQNParams(ever_source="both")


def test_the_aircraft_channel_shows_every_other_aircraft_in_the_view():
    belief = np.zeros((100, 100), bool)
    pos = np.array([[105.0, 505.0], [205.0, 505.0], [105.0, 305.0], [805.0, 505.0]])  # 100 m ahead, 200 m right,
    ctx = DecisionContext(pos, np.zeros(4), np.zeros(4), 0.0, belief, belief, np.zeros((100, 100)))  # 700 m ahead
    nearest = encode_states(ctx, WORLD, DQNParams())
    images, scalars = encode_states(ctx, WORLD, DQNParams(others="channel"))
    assert images.shape == (4, 4, 50, 50) and nearest[0].shape == (4, 3, 50, 50)
    assert np.array_equal(images[:, :3], nearest[0]) and np.array_equal(scalars, nearest[1])  # the same, and more
    marks = images[0, 3] > 0
    centre, ahead, right = marks[23:27, 23:27], marks[27:32, 23:27], marks[23:27, 12:17]
    assert centre.any() and ahead.any() and right.any()  # its own, the one 100 m ahead, the one 200 m right
    assert marks.sum() == centre.sum() + ahead.sum() + right.sum()  # not the one 700 m ahead: out of the view
    with pytest.raises(ValueError, match="others=all must be one of nearest, channel"):
        DQNParams(others="all")


def test_relative_pose_scalars():
    ctx = DecisionContext(np.array([[0.0, 0.0], [0.0, 300.0]]), np.array([0.0, np.pi]), np.deg2rad([10.0, -20.0]),
                          0.0, None, np.zeros((100, 100), bool), np.zeros((100, 100)))
    s = relative_pose_scalars(ctx, np.deg2rad(50))
    assert s[0].tolist() == pytest.approx([0.3, 0.5, 1.0, 0.2, -0.4], abs=1e-6)
    assert s[1].tolist() == pytest.approx([0.3, 0.5, -1.0, -0.4, 0.2], abs=1e-6)


def test_network_shapes_follow_the_params():
    import torch

    for params in (DQNParams(), DQNParams(image_size=32, conv_filters=8, conv_layers=2)):
        q = QNetwork(params)
        out = q(torch.zeros((4, 3, params.image_size, params.image_size), dtype=torch.uint8), torch.zeros((4, 5)))
        assert out.shape == (4, 2)


def test_dqn_controller_needs_a_policy_file(tmp_path):
    with pytest.raises(PolicyError, match="not found"):
        make_controller(ControllerParams(kind=ControllerKind.dqn, policy=str(tmp_path / "none.pt")), WORLD,
                        PenaltyParams(), RewardParams())
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not a torch file")
    with pytest.raises(PolicyError, match=f"policy {bad} is damaged: not a whole zip archive"):
        make_controller(ControllerParams(kind=ControllerKind.dqn, policy=str(bad)), WORLD, PenaltyParams(),
                        RewardParams())


def test_the_heuristic_steers_to_the_ever_burned_map_and_then_the_grid_centre_without_a_belief():
    """With an empty belief map it steers to the nearest cell ever believed burning; with nothing believed
    anywhere, to the start block's centre."""
    h = HeuristicController(WORLD)
    pos = np.array([[100.0, 100.0], [900.0, 900.0]])
    empty = np.zeros((100, 100), bool)
    ever = empty.copy()
    ever[20, 30] = True  # the centre of cell (row 20, column 30): (305 m, 205 m)
    ctx = DecisionContext(pos, np.zeros(2), np.zeros(2), 0.0, empty, ever, np.zeros((100, 100)))
    np.testing.assert_allclose(h.targets(ctx), [[305.0, 205.0], [305.0, 205.0]])
    nothing = DecisionContext(pos, np.zeros(2), np.zeros(2), 0.0, empty, empty, np.zeros((100, 100)))
    np.testing.assert_allclose(h.targets(nothing), [WORLD.fire.centre_m] * 2)
    actions = h.act(nothing)  # both head east: the centre is to the left of aircraft 0, behind-right of 1
    assert actions.tolist() == [1, 0]
