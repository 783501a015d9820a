"""A reward of one's own: the paper's reward with a hard separation term, for teams of aircraft.

The paper's reward pushes two aircraft apart with a soft ``1.5 exp(-rho / 100 m)``. With more aircraft a
policy can still bunch them over one stretch of the front (docs/extending.md, "More aircraft"). This reward
adds ``separation_weight * max(0, 1 - rho / min_separation_m)``: nothing beyond ``min_separation_m`` from the
nearest other aircraft, rising to ``separation_weight`` at 0 m. With ``separation_weight: 0`` it is the paper's
reward exactly.

    PYTHONPATH=examples/plugins wfmon train hydra.searchpath=[file://examples/plugins/conf] \
        reward_model=separation aircraft.count=4 train.name=dqn_ekf_off_sep4
"""

from __future__ import annotations

import numpy as np

from wfmon.task.reward import PenaltyParams, RewardParams, RewardTerms, paper_reward


class SeparationReward:
    """The paper's reward less a hard separation penalty (:class:`wfmon.task.reward.RewardFunction`).

    Args:
        reward, penalty: the paper's reward constants and the over-fire penalty (passed by wfmon).
        separation_weight: the penalty at zero distance, in newly observed cells.
        min_separation_m: the distance below which it applies.
    """

    def __init__(self, reward: RewardParams, penalty: PenaltyParams, separation_weight: float = 5.0,
                 min_separation_m: float = 150.0):
        if separation_weight < 0 or min_separation_m <= 0:
            raise ValueError("separation_weight must be >= 0 and min_separation_m > 0")
        self.reward, self.penalty = reward, penalty
        self.separation_weight, self.min_separation_m = separation_weight, min_separation_m

    def __call__(self, terms: RewardTerms) -> np.ndarray:
        crowding = np.clip(1.0 - terms.nearest_m / self.min_separation_m, 0.0, 1.0)  # 0 when alone (inf)
        return paper_reward(terms, self.reward, self.penalty) - self.separation_weight * crowding
