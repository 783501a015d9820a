"""Controllers: one ``Controller`` protocol, one short module per controller.

A config's ``controller.kind`` names a built-in: ``random``, ``heuristic``, ``receding_horizon`` (its coverage
objective), ``receding_horizon_reward`` (the same search on the DQN's reward) or ``dqn`` (a trained policy
file). Each kind's ``_target_`` is in :data:`TARGETS`, and it is built as a plug-in is
(:func:`wfmon.compose.plugins.build`, or :func:`make_controller` without a config).
"""

from __future__ import annotations

import dataclasses
import enum
from dataclasses import dataclass, field

from wfmon.control.heuristic import HeuristicController, HeuristicParams
from wfmon.control.random import RandomController
from wfmon.control.receding_horizon import RecedingHorizonController, RecedingHorizonParams
from wfmon.resolve import call_offering, resolve
from wfmon.task.decision import Controller, DecisionContext, World
from wfmon.task.reward import PenaltyParams, RewardParams


class ControllerKind(enum.StrEnum):
    random = "random"
    heuristic = "heuristic"
    receding_horizon = "receding_horizon"
    receding_horizon_reward = "receding_horizon_reward"  # the same search on the DQN's reward
    dqn = "dqn"


TARGETS: dict[ControllerKind, str] = {
    ControllerKind.random: "wfmon.control.random.RandomController",
    ControllerKind.heuristic: "wfmon.control.heuristic.HeuristicController.from_config",
    ControllerKind.receding_horizon: "wfmon.control.receding_horizon.RecedingHorizonController.from_config",
    ControllerKind.receding_horizon_reward: "wfmon.control.receding_horizon.RecedingHorizonController.on_reward",
    ControllerKind.dqn: "wfmon.control.dqn.DQNController.load",
}
"""Each built-in kind's ``_target_``: the callable that builds it, offered ``world``, ``penalty``, ``reward`` and
the schema's fields (``heuristic``, ``receding_horizon``, ``policy``) by name. It follows from the kind, the key
that results and sweeps name a controller by, so it is not a config key of its own (nor in the config hash)."""


@dataclass
class ControllerParams:
    """``kind`` picks the controller; the other fields configure each kind."""

    kind: ControllerKind = ControllerKind.random
    heuristic: HeuristicParams = field(default_factory=HeuristicParams)
    receding_horizon: RecedingHorizonParams = field(default_factory=RecedingHorizonParams)
    policy: str = ""  # dqn: path of a trained policy (results/policies/*.pt)
    label: str = ""  # results name the controller <kind>_<label> (dqn_finetune: an ablation's policies)

    key = "controller"  # what wfmon.compose.plugins.build reads of a piece (its Buildable protocol)

    @property
    def kwargs(self) -> dict:
        """Nothing is passed as it is: a built-in's fields are offered (:attr:`offers`)."""
        return {}

    @property
    def origin(self) -> str:
        return f"controller={self.results_name}"

    @property
    def target(self) -> str:
        """The dotted path that builds this kind."""
        return TARGETS[self.kind]

    @property
    def offers(self) -> dict:
        """The fields a kind's target may ask for."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "kind"}

    @property
    def results_name(self) -> str:
        """The ``controller`` column of this controller's episodes."""
        return f"{self.kind}_{self.label}" if self.label else str(self.kind)

    @property
    def flies_network(self) -> bool:
        """Whether it flies a trained network from its ``policy`` file."""
        return flies_network(self.kind)

    @property
    def plans_on_the_paper_reward(self) -> bool:
        """Whether it plans on the paper's reward, compiled (no reward of one's own can replace it)."""
        return self.kind == ControllerKind.receding_horizon_reward


def flies_network(kind: str) -> bool:
    """Whether a controller of ``kind`` (a config's ``controller.kind``) flies a trained network."""
    return kind == ControllerKind.dqn


def make_controller(params: ControllerParams, world: World, penalty: PenaltyParams, reward: RewardParams) -> Controller:
    """The built-in controller ``params`` names, by its target (for code that has no config: benchmarks, tests).

    Raises:
        PolicyError: ``dqn`` without a loadable policy (the message names the file).
    """
    return call_offering(resolve(params.target), {}, {"world": world, "penalty": penalty, "reward": reward,
                                                       **params.offers})


__all__ = ["Controller", "ControllerKind", "ControllerParams", "DecisionContext", "HeuristicController",
           "RandomController", "RecedingHorizonController", "TARGETS", "World", "flies_network", "make_controller"]
