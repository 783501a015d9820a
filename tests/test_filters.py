"""Belief filters: the EKF's convergence, the particle filter's model, weights, wind and map estimates."""

import numba
import numpy as np
import pytest

from wfmon.belief import EKFBelief, EKFParams, FilterSet, ParticleFilter, PFParams
from wfmon.belief.ekf import Innovation
from wfmon.belief.particle import _propagate
from wfmon.control import RandomController
from wfmon.sim.camera import Observations
from wfmon.sim.fire import Fire, FireParams, Ignition, spread_kernel
from wfmon.sim.world import WildfireEnv
from wfmon.task.episode import run_episode

REFERENCE_EKF = EKFParams(sigma0=0.01, innovation=Innovation.mean, clip=True, threshold=0.6, mu0_start_block=1.0)


def test_reference_ekf_params_match_the_yaml():
    from importlib.resources import files

    import yaml

    assert EKFParams.reference() == REFERENCE_EKF
    reference = yaml.safe_load(files("wfmon.conf").joinpath("ekf", "reference.yaml").read_text())
    assert EKFParams(**reference) == REFERENCE_EKF


def full_observation(burning: np.ndarray, rng: np.random.Generator, error_rate: float) -> Observations:
    """Every cell observed once, each bit flipped with probability error_rate."""
    cells = np.arange(burning.size)
    bits = burning.reshape(-1) ^ (rng.random(burning.size) < error_rate)
    return Observations(cells, bits, np.array([0, burning.size]))


@pytest.mark.parametrize("params, accuracy", [(REFERENCE_EKF, 0.99), (EKFParams(), 0.88)])
def test_ekf_converges_on_a_static_fully_observed_map(params, accuracy):
    """The reference form converges; the paper's indicator innovation settles near 1 - e.

    With h = 1{mu > 0.5}, a correct observation moves mu only when it is on the
    wrong side of 0.5, and each flipped bit moves it by the gain: every cell
    hovers at the threshold, so about a tenth are wrong at any time.
    """
    truth = np.random.default_rng(1).random((100, 100)) < 0.3
    ekf = EKFBelief(params, FireParams())
    rng = np.random.default_rng(2)
    correct = []
    for _ in range(60):
        ekf.update(full_observation(truth, rng, 0.1))
        correct.append((ekf.belief() == truth).mean())
    assert np.mean(correct[-20:]) > accuracy
    assert np.isfinite(ekf.mu).all() and (ekf.sigma > 0).all()


def test_ekf_touches_only_observed_cells_and_counts_repeats():
    ekf = EKFBelief(EKFParams(), FireParams())
    before = ekf.mu.copy()
    obs = Observations(np.array([5, 5, 7]), np.array([True, True, False]), np.array([0, 3]))
    ekf.update(obs)
    changed = np.flatnonzero(ekf.mu.reshape(-1) != before.reshape(-1))
    assert changed.tolist() == [5]
    assert ekf.belief().reshape(-1)[5]  # two sightings: 0 -> 0.306 -> 0.563
    assert ekf.sigma.reshape(-1)[7] < 0.1 + 0.01  # 7 was updated (variance fell) though its mean stayed


def test_ekf_reference_prior_lights_the_start_block():
    ekf = EKFBelief(REFERENCE_EKF, FireParams())
    assert ekf.belief().sum() == 25 and ekf.belief()[48:53, 48:53].all()


def eq2_ignition(b, wind, norm, additive):
    """Eq. 2 summed offset by offset over the 5 x 5 box, from the paper's kernel (not the package's):
    P(s <- s') = max(0, 1 + sgn(dx) w_x + sgn(dy) w_y) / (|d|^2 norm), d = s - s'."""
    size = b.shape[0]
    padded = np.pad(b, 2)
    terms = []
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            if dx == dy == 0:
                continue
            p = max(0.0, 1 + np.sign(dx) * wind[0] + np.sign(dy) * wind[1]) / ((dx * dx + dy * dy) * norm)
            terms.append(p * padded[2 - dy : 2 - dy + size, 2 - dx : 2 - dx + size])  # the source at s - d
    terms = np.array(terms)
    return np.minimum(1.0, terms.sum(0)) if additive else 1 - np.prod(1 - terms, axis=0)


def numpy_propagation(b, fuel, wind, norm=22.0, additive=False):
    """Sec. V's equations written plainly with numpy, for one particle."""
    rho = eq2_ignition(b, wind, norm, additive)
    f = fuel.copy()
    new = f * (1 - b[..., None])
    new[..., :-1] += f[..., 1:] * b[..., None]
    new[..., 0] = f[..., 0] + f[..., 1] * b
    return (1 - new[..., 0]) * ((1 - b) * rho + b), new


@pytest.mark.parametrize("ignition", list(Ignition))
def test_particle_propagation_is_sec5_and_conserves_fuel_mass(ignition):
    rng = np.random.default_rng(3)
    size = 30
    b = np.where(rng.random((2, size, size)) < 0.2, rng.random((2, size, size)), 0.0)
    b[:, :3] = 0
    b[:, -3:] = 0
    fuel = rng.random((2, size, size, 21)).astype(np.float32)
    fuel /= fuel.sum(-1, keepdims=True)
    wind = rng.uniform(-1, 1, (2, 2))
    additive = ignition == Ignition.additive
    box = np.array([[0, size - 1, 0, size - 1]] * 2)
    got_b, got_f = b.copy(), fuel.copy()
    slot = np.array([1, 0])  # particle p in row slot[p]: the kernels follow the particles, not the rows
    kernel = spread_kernel(wind[slot], 22.0)
    _propagate(got_b, got_f, slot, kernel, additive, 0.0, box, np.empty((numba.config.NUMBA_NUM_THREADS,
                                                                          size + 4, size + 4)))
    for p in range(2):
        want_b, want_f = numpy_propagation(b[p], fuel[p].astype(float), wind[p], additive=additive)
        np.testing.assert_allclose(got_b[p], want_b, atol=1e-6)
        np.testing.assert_allclose(got_f[p], want_f, atol=1e-6)
    np.testing.assert_allclose(got_f.sum(-1), 1.0, atol=1e-5)
    assert got_b.min() >= 0 and got_b.max() <= 1


def test_pf_mean_map_is_the_true_fire_with_exact_wind_and_noise_free_full_views():
    params = FireParams()
    rng = np.random.default_rng(4)
    fire = Fire.sample(params, rng, wind=np.array([0.4, -0.3]))
    # Noise-free images, a filter whose observation model knows it, and no pruning: a cell whose
    # model fuel is nearly spent would otherwise fall to exactly b = 0, which no image can raise.
    pf = ParticleFilter(PFParams(particles=8, wind_walk_var=0.0, obs_accuracy=1.0, prune_below=0.0), params)
    pf.reset(np.random.default_rng(5), wind=fire.wind[0])
    obs_rng = np.random.default_rng(6)
    for _ in range(30):
        fire.step(rng)
        pf.predict()
        pf.update(full_observation(fire.burning[0], obs_rng, 0.0))
    assert np.array_equal(pf.belief(), fire.burning[0])
    np.testing.assert_allclose(pf.wind_estimate(), fire.wind[0])


def test_pf_wind_error_on_fully_observed_fires_beats_guessing_no_wind():
    params = FireParams()
    errors, guesses = [], []
    for seed in range(4):
        rng = np.random.default_rng(seed)
        fire = Fire.sample(params, rng)
        pf = ParticleFilter(PFParams(), params)
        pf.reset(np.random.default_rng(100 + seed))
        for _ in range(40):
            fire.step(rng)
            pf.predict()
            pf.update(full_observation(fire.burning[0], rng, 0.1))
        errors.append(np.linalg.norm(pf.wind_estimate() - fire.wind[0]))
        guesses.append(np.linalg.norm(fire.wind[0]))
    assert np.mean(errors) < 0.5 * np.mean(guesses)


def test_pf_weights_stay_finite_and_normalised_and_probabilities_in_range():
    params = FireParams(edge_margin=0)
    rng = np.random.default_rng(7)
    fire = Fire.sample(params, rng)
    pf = ParticleFilter(PFParams(particles=12), params)
    pf.reset(np.random.default_rng(8))
    for step in range(120):  # far past the fire reaching the edge, six resamplings
        fire.step(rng)
        pf.predict()
        for _ in range(5):
            pf.update(full_observation(fire.burning[0], rng, 0.25))
        w = pf.weights()
        assert np.isfinite(pf.loglik).all() and np.isfinite(w).all()
        assert w.sum() == pytest.approx(1.0) and w.min() >= 0
    assert 0 <= pf.b.min() and pf.b.max() <= 1
    assert 0 <= pf.fuel.min() and pf.fuel.max() <= 1 + 1e-6
    np.testing.assert_allclose(pf.fuel.sum(-1), 1.0, atol=1e-4)
    assert np.abs(pf.wind).max() <= 1.0
    prob = pf.burn_probability()
    assert 0 <= prob.min() and prob.max() <= 1


def test_pf_resamples_every_20_fire_steps():
    pf = ParticleFilter(PFParams(particles=6), FireParams())
    pf.reset(np.random.default_rng(9))
    pf.loglik[:] = [0, -50, -50, -50, -50, -50]  # one particle dominates
    winner = pf.wind[0].copy()
    for _ in range(19):
        pf.predict()
    assert pf.loglik[0] == 0 and pf.loglik[1] == -50
    pf.predict()
    assert np.all(pf.loglik == 0)
    assert np.abs(pf.wind - winner).max() < 0.2  # all copies of the winner (plus one walk step)


@pytest.mark.slow  # over 2 s: the quick subset stays under 2 minutes
def test_pf_map_beats_ekf_map_on_random_trajectories():
    pf_errors, ekf_errors = [], []
    for seed in range(8):
        env = WildfireEnv()
        ekf = EKFBelief(EKFParams(), env.fire_params)
        pf = ParticleFilter(PFParams(), env.fire_params)
        m_ekf = run_episode(env, RandomController(), seed, FilterSet(belief=ekf))
        m_pf = run_episode(env, RandomController(), seed, FilterSet(belief=pf))
        ekf_errors.append(m_ekf.belief_map_error)
        pf_errors.append(m_pf.belief_map_error)
    assert np.mean(pf_errors) < 0.9 * np.mean(ekf_errors)


def test_the_reward_ekf_runs_apart_from_a_different_belief_ekf():
    from wfmon.belief import FilterChoice, FilterKind, make_filters

    fire = FireParams()
    shared = make_filters(FilterChoice(FilterKind.ekf, False), EKFParams(), PFParams(), fire, EKFParams(),
                          error_rate=0.1)
    assert shared.reward is shared.belief and len(shared.all()) == 1
    apart = make_filters(FilterChoice(FilterKind.ekf, False), EKFParams(), PFParams(), fire, EKFParams.reference(),
                         error_rate=0.1)
    assert apart.reward is not apart.belief and apart.reward.params == EKFParams.reference()
    pf = make_filters(FilterChoice(FilterKind.pf, False), EKFParams(), PFParams(), fire, EKFParams.reference(),
                      error_rate=0.1)
    assert isinstance(pf.belief, ParticleFilter) and pf.reward.params == EKFParams.reference()


@pytest.mark.parametrize("params, most", [(EKFParams(), None), (EKFParams.reference(), 0.1)])
def test_false_alarms_in_the_map_the_reward_counts(params, most):
    """The paper's EKF believes most noisy first sightings; the reference's keeps false alarms rare.

    This is why the reward counts the reference EKF by default (docs/model.md, "The reward's EKF"):
    with the paper's, two thirds of the rewarded cells never burn, and a DQN learns to chase noise.
    """
    from wfmon.control import HeuristicController, World
    from wfmon.sim.aircraft import AircraftParams
    from wfmon.sim.camera import CameraParams

    fire = FireParams()
    env = WildfireEnv(fire, AircraftParams(), CameraParams())
    ekf = EKFBelief(params, fire)
    ever_true = np.zeros((fire.size, fire.size), dtype=bool)
    state = {}

    def watch(episode, actions):
        if "ever" not in state:  # what burned during the pre-steps, before the first images
            ever_true[:] = env.fire.burning[0] | (env.fire.fuel[0] < env.fire.initial_fuel[0])
        ever_true[:] |= env.burning
        state["ever"] = episode.tracker.ever

    controller = HeuristicController(World(fire, AircraftParams(), CameraParams()))
    metrics = run_episode(env, controller, 1, FilterSet(ekf, None, ekf), on_decision=watch)
    false = (state["ever"] & ~ever_true).sum()
    assert metrics.rewarded_false_cells == false
    share = false / state["ever"].sum()
    if most is None:
        assert share > 0.4
    else:
        assert share < most


@pytest.mark.parametrize("overrides, accuracy", [([], 0.8), (["camera.error_rate=0.35"], 0.65),
                                                 (["camera.error_rate=0.35", "pf.cap_accuracy=false"], 0.8),
                                                 (["camera.error_rate=0.35", "profile=reference"], 0.8),
                                                 (["camera.error_rate=0.7"], 0.5)])
def test_the_pf_is_never_surer_of_an_image_than_the_camera(overrides, accuracy):
    from wfmon.compose.build import make_filters_for
    from wfmon.compose.config import load_config

    _, cfg = load_config(["filter=pf", *overrides])
    assert make_filters_for(cfg).belief.params.obs_accuracy == pytest.approx(accuracy)


def test_the_episode_keeps_the_controllers_own_ever_believed_map():
    from wfmon.belief import FilterChoice, FilterKind, make_filters
    from wfmon.task.episode import Episode

    env = WildfireEnv()
    episode = Episode(env, make_filters(FilterChoice(FilterKind.pf, False), EKFParams(), PFParams(),
                                        env.fire_params, EKFParams.reference(),
                                        error_rate=env.camera_params.error_rate))
    episode.reset(0)
    union = episode.belief.copy()
    for _ in range(20):
        episode.step(np.zeros(env.n_aircraft, dtype=int))
        union |= episode.belief
    ctx = episode.context()
    assert np.array_equal(ctx.belief_ever, union) and (ctx.belief_ever & ~ctx.belief).any()
    assert not np.array_equal(ctx.belief_ever, ctx.ever)  # the PF's, not the reward EKF's
    episode.reset(1)
    assert np.array_equal(episode.context().belief_ever, episode.belief)


def test_pf_does_not_resample_before_any_evidence():
    """The 30 pre-steps see no image: every wind hypothesis must survive them (with the walk off, all 40 distinct)."""
    pf = ParticleFilter(PFParams(wind_walk_var=0.0), FireParams())
    for seed in range(5):
        pf.reset(np.random.default_rng(seed))
        assert len(np.unique(pf.wind, axis=0)) == 40
        assert np.array_equal(pf._slot, np.arange(40))
    for _ in range(40):  # nor later while nothing is observed
        pf.predict()
    assert len(np.unique(pf.wind, axis=0)) == 40
    old = ParticleFilter(PFParams(wind_walk_var=0.0, resample_without_evidence=True), FireParams())
    old.reset(np.random.default_rng(0))
    assert len(np.unique(old.wind, axis=0)) < 35  # the schedule as it was: hypotheses drawn away at random
