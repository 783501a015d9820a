"""Configs: the yaml files match the schemas, profiles switch, bad input is one line."""

import dataclasses
import math
from pathlib import Path

import pytest
import yaml

from wfmon.belief import EKFParams, FilterKind, PFParams
from wfmon.compose.config import Config, ConfigError, RenderParams, load_config
from wfmon.control import ControllerKind
from wfmon.control.features import DQNParams
from wfmon.control.heuristic import HeuristicParams
from wfmon.control.receding_horizon import RecedingHorizonParams
from wfmon.learn.params import TrainParams
from wfmon.sim.aircraft import AircraftParams
from wfmon.sim.camera import CameraParams
from wfmon.sim.fire import FireParams, Ignition
from wfmon.task.reward import PenaltyParams, RewardParams


def test_yaml_defaults_are_the_schema_defaults():
    _, cfg = load_config([])
    assert cfg.fire == FireParams()
    assert cfg.aircraft == AircraftParams()
    assert cfg.camera == CameraParams()
    assert cfg.ekf == EKFParams() and cfg.pf == PFParams()
    assert cfg.profile_name == "default"


def test_profiles():
    _, ref = load_config(["profile=reference"])
    assert ref.fire.ignition == Ignition.additive and ref.aircraft.decision_dt_s == 0.5
    _, text = load_config(["profile=paper_text"])
    assert text.fire.ignition == Ignition.product and text.aircraft.decision_dt_s == pytest.approx(0.1)
    assert ref.ekf.innovation.value == "mean" and ref.ekf.threshold == 0.6 and ref.ekf.mu0_start_block == 1.0
    assert ref.pf.ignition == Ignition.additive and ref.pf.kernel_norm == 25.0 and ref.pf.resample_min_seen == 180
    _, default = load_config([])
    assert default.ekf.innovation.value == "indicator" and default.filter.kind == FilterKind.ekf
    assert default.filter.passive_pf and default.pf.particles == 40
    _, override = load_config(["profile=reference", "fire.ignition=product"])
    assert override.fire.ignition == Ignition.product


def test_a_profile_flies_and_trains_its_own_policies_and_keeps_the_baselines_hashes():
    from wfmon.jobs.identity import config_hash, run_name

    dqn = ["controller=dqn", "filter=pf", "penalty=low"]
    for profile, policy in (("default", "dqn_pf_low.pt"), ("reference", "dqn_pf_low_reference.pt"),
                            ("paper_text", "dqn_pf_low.pt")):
        _, cfg = load_config([f"profile={profile}", *dqn])
        assert cfg.controller.policy == f"results/policies/{policy}"
        assert run_name(cfg) == policy.removesuffix(".pt")  # wfmon train writes the file the profile flies
    _, named = load_config(["profile=reference", *dqn, "train.name=mine"])
    assert run_name(named) == "mine"
    # where the policies are found is not what a baseline evaluates: its hash is the one stored before the key
    heuristic = ["profile=reference", "controller=heuristic", "penalty=high"]
    assert config_hash(load_config(heuristic)[0]) == config_hash(load_config([*heuristic, "policy_suffix="])[0])


def test_the_reward_counts_the_reference_ekf_unless_told_otherwise():
    _, default = load_config([])
    assert default.reward_ekf == EKFParams.reference() != default.ekf
    _, ref = load_config(["profile=reference"])
    assert ref.reward_ekf == ref.ekf == EKFParams.reference()
    _, text = load_config(["profile=paper_text"])
    assert text.reward_ekf == text.ekf == EKFParams()
    _, literal = load_config(["ekf@reward_ekf=default"])
    assert literal.reward_ekf == literal.ekf
    _, ref_yaml = load_config(["ekf=reference"])
    assert ref_yaml.ekf == EKFParams.reference()


def test_overrides_reach_the_params():
    _, cfg = load_config(["fire.wind_max=0.5", "camera.error_rate=0.25", "aircraft.count=3", "seed=9"])
    assert (cfg.fire.wind_max, cfg.camera.error_rate, cfg.aircraft.count, cfg.seed) == (0.5, 0.25, 3, 9)


@pytest.mark.parametrize("override, names", [
    ("fire.foo=1", "fire.foo"),
    ("fire.size=-3", "fire.size"),
    ("camera.error_rate=1.5", "camera.error_rate"),
    ("camera.error_rate=-0.1", "camera.error_rate"),
    ("aircraft.count=0", "aircraft.count"),
    ("fire=nope", "fire/nope"),
    ("fire.ignition=sum", "fire.ignition"),
    ("aircraft.decision_dt_s=0.25", "aircraft.decision_dt_s"),
    ("time_limit_s=-1", "time_limit_s"),
    ("seed=-2", "seed"),
    ("render.fps=0", "render.fps"),
    ("fire.wind_max=30", "fire.kernel_norm"),
    ("pf.particles=-40", "pf.particles"),
    ("ekf.r=0", "ekf.r"),
    ("pf.obs_accuracy=1.5", "pf.obs_accuracy"),
    ("filter.kind=kalman", "filter.kind"),
    ("controller=nope", "controller/nope"),
    ("controller.kind=nope", "controller.kind"),
    ("penalty.over_fire=-1", "penalty.over_fire"),
    ("train.samples=-5", "train.samples"),
    # Not finite: NaN passes every bound's comparison and inf overflows the counts derived from it.
    ("camera.error_rate=nan", "camera.error_rate"),
    ("fire.wind_max=nan", "fire.wind_max"),
    ("fire.wind_max=-inf", "fire.wind_max"),
    ("time_limit_s=inf", "time_limit_s"),
    ("time_limit_s=nan", "time_limit_s"),
    ("pf.obs_accuracy=nan", "pf.obs_accuracy"),
    ("penalty.over_fire=inf", "penalty.over_fire"),
    ("aircraft.decision_dt_s=inf", "aircraft.decision_dt_s"),
    ("aircraft.integration_dt_s=nan", "aircraft.integration_dt_s"),
    ("camera.roll_deg=[-40,nan]", "camera.roll_deg"),
    ("ekf.q=nan", "ekf.q"),
    ("train.lr=inf", "train.lr"),
    ("render.frame_every_s=nan", "render.frame_every_s"),
    ("controller=receding_horizon", None),
])
def test_bad_config_raises_a_one_line_error_naming_the_key(override, names):
    if names is None:  # a control: valid
        load_config([override])
        return
    with pytest.raises(ConfigError) as err:
        load_config([override])
    assert names in str(err.value) and "\n" not in str(err.value)


NON_FINITE_SCHEMAS = [FireParams, AircraftParams, CameraParams, EKFParams, PFParams, RewardParams, PenaltyParams,
                      DQNParams, TrainParams, HeuristicParams, RecedingHorizonParams, RenderParams, Config]


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
@pytest.mark.parametrize("schema", NON_FINITE_SCHEMAS, ids=lambda s: s.__name__)
def test_every_float_field_rejects_non_finite_values_by_name(schema, bad):
    """Built directly (as code and tests do), each float field, bounded or not, refuses NaN and +-inf."""
    default, checked = schema(), 0
    for f in dataclasses.fields(schema):
        if f.type == "float":
            value = bad
        elif f.type == "list[float]":
            value = [*getattr(default, f.name)[:-1], bad]
        else:
            continue
        with pytest.raises(ValueError, match=f"^{f.name}=.* finite"):
            dataclasses.replace(default, **{f.name: value})
        checked += 1
    assert checked


def test_controller_and_penalty_groups():
    _, cfg = load_config(["controller=dqn", "filter=pf", "penalty=high"])
    assert cfg.controller.kind == ControllerKind.dqn and cfg.controller.policy == "results/policies/dqn_pf_high.pt"
    assert cfg.penalty == PenaltyParams(name="high", over_fire=5.0)
    with pytest.raises(ConfigError, match="execute"):
        load_config(["controller=receding_horizon", "controller.receding_horizon.execute=30"])


@pytest.mark.parametrize("override, names", [("fire.foo=1", "fire.foo"), ("camera.error_rate=2", "camera.error_rate")])
def test_cli_bad_config_is_one_line_and_nonzero(cli, tmp_path, override, names):
    proc = cli("simulate", override, f"out_dir={tmp_path}")
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and names in lines[0]
    assert "Traceback" not in proc.stderr
    assert not any(tmp_path.iterdir())


def test_every_config_field_is_in_the_yaml():
    """Each group file lists every key of its schema, so conf/ documents the whole model."""
    from importlib.resources import files

    import yaml

    conf = files("wfmon.conf")
    groups = [("fire", FireParams), ("aircraft", AircraftParams), ("camera", CameraParams), ("ekf", EKFParams),
              ("pf", PFParams), ("reward", RewardParams), ("dqn", DQNParams), ("train", TrainParams)]
    for group, schema in groups:
        keys = set(yaml.safe_load(conf.joinpath(group, "default.yaml").read_text()))
        assert keys == {f.name for f in dataclasses.fields(schema)}, group
    for name, schema in [("heuristic", HeuristicParams), ("receding_horizon", RecedingHorizonParams)]:
        keys = set(yaml.safe_load(conf.joinpath("controller", f"{name}.yaml").read_text())[name])
        assert keys == {f.name for f in dataclasses.fields(schema)}, name


def test_cli_unwritable_out_dir_is_one_line(cli, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    proc = cli("simulate", "-q", "time_limit_s=1", f"out_dir={blocker}/x")
    assert proc.returncode == 2
    assert proc.stderr.startswith("error: cannot write") and len(proc.stderr.splitlines()) == 1


def test_every_key_of_every_schema_has_a_role():
    """A new top-level key or ``train`` key without a role in wfmon.jobs.identity fails here: it would otherwise be in,
    or out of, the config hash and the training fingerprint by accident."""
    from dataclasses import fields

    from wfmon.compose.config import Config
    from wfmon.jobs.identity import KEYS, TRAIN_SUBKEYS
    from wfmon.learn.params import TrainParams

    assert {f.name for f in fields(Config)} == set(KEYS) - {"hydra"}  # hydra: Hydra's own node
    assert {f.name for f in fields(TrainParams)} == set(TRAIN_SUBKEYS)


def test_the_folder_names_of_a_multirun_leave_out_what_identity_says():
    from dataclasses import fields

    from wfmon.compose.config import EvaluateParams
    from wfmon.jobs.identity import folder_name_excludes

    conf = yaml.safe_load((Path(__file__).parents[1] / "conf" / "config.yaml").read_text())
    excluded = conf["hydra"]["job"]["config"]["override_dirname"]["exclude_keys"]
    expected = folder_name_excludes([f.name for f in fields(EvaluateParams)])
    assert excluded == expected


def test_every_train_key_is_part_of_a_run_s_fingerprint_or_said_not_to_be():
    from dataclasses import fields

    from wfmon.compose.config import load_config
    from wfmon.jobs.identity import TRAIN_RUN_SUBKEYS, training_config
    from wfmon.learn.params import TrainParams

    assert set(TRAIN_RUN_SUBKEYS) < {f.name for f in fields(TrainParams)}
    raw, _ = load_config([])
    fingerprinted = training_config(raw)
    for key in TRAIN_RUN_SUBKEYS:
        assert f"\n  {key}:" not in fingerprinted
    assert "\n  lr:" in fingerprinted and "\n  gamma:" in fingerprinted
