"""Controllers: one ``Controller`` protocol, one short module per controller.

``make_controller`` builds the one a config names: ``random``, ``heuristic``,
``receding_horizon`` (its coverage objective), ``receding_horizon_reward`` (the
same search on the DQN's reward) or ``dqn`` (a trained policy file).
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field

from wfmon.control.heuristic import HeuristicController, HeuristicParams
from wfmon.control.random import RandomController
from wfmon.control.receding_horizon import RecedingHorizonController, RecedingHorizonParams
from wfmon.task.decision import Controller, DecisionContext, World
from wfmon.task.reward import PenaltyParams, RewardParams


class ControllerKind(enum.StrEnum):
    random = "random"
    heuristic = "heuristic"
    receding_horizon = "receding_horizon"
    receding_horizon_reward = "receding_horizon_reward"  # the same search on the DQN's reward
    dqn = "dqn"


@dataclass
class ControllerParams:
    """``kind`` picks the controller; the other fields configure each kind."""

    kind: ControllerKind = ControllerKind.random
    heuristic: HeuristicParams = field(default_factory=HeuristicParams)
    receding_horizon: RecedingHorizonParams = field(default_factory=RecedingHorizonParams)
    policy: str = ""  # dqn: path of a trained policy (results/policies/*.pt)
    label: str = ""  # results name the controller <kind>_<label> (dqn_finetune: an ablation's policies)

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
    """The controller a config names.

    Raises:
        ValueError: ``dqn`` without a loadable policy (the message names the file).
    """
    if params.kind == ControllerKind.heuristic:
        return HeuristicController(world, params.heuristic, penalty.over_fire)
    if params.kind == ControllerKind.receding_horizon:
        return RecedingHorizonController(world, params.receding_horizon, penalty, reward)
    if params.kind == ControllerKind.receding_horizon_reward:
        return RecedingHorizonController(world, params.receding_horizon, penalty, reward, objective="reward")
    if params.kind == ControllerKind.dqn:
        from wfmon.control.dqn import DQNController

        return DQNController.load(params.policy, world)
    return RandomController()


__all__ = ["Controller", "ControllerKind", "ControllerParams", "DecisionContext", "HeuristicController",
           "RandomController", "RecedingHorizonController", "World", "flies_network", "make_controller"]
