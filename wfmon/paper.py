"""The paper's results, read from the pgfplots coordinates of its Fig. 3.

Each curve's points run from the most to the least penalised level; the levels
are matched to this project's ``penalty`` options (DQN: high, low, off;
receding horizon: max, high, low, off; heuristic: high, off). For DQN + EKF,
``passive_map_error`` is the paper's "EKF + PF" curve and ``wind_error`` that
particle filter's.
"""

from __future__ import annotations

FIG3_COLUMNS = ("method", "penalty", "fire_cells_flown_over", "fire_cells_observed", "belief_map_error", "wind_error",
                "passive_map_error")
FIG3 = [
    ('dqn_ekf', 'high', 23.6, 2044.35, 1257.6, 0.1924, 395.85),
    ('dqn_ekf', 'low', 1230.8, 2377.15, 933.75, 0.2123, 372.75),
    ('dqn_ekf', 'off', 3368.15, 2745.6, 531.55, 0.1851, 240.5),
    ('dqn_pf', 'high', 35.3, 2089.25, 393.45, 0.1832, None),
    ('dqn_pf', 'low', 1508.35, 2424.4, 343.6, 0.1676, None),
    ('dqn_pf', 'off', 4583.75, 2761.9, 238.35, 0.1464, None),
    ('receding_horizon', 'max', 139.5, 1358.05, 665.45, 0.3065, None),
    ('receding_horizon', 'high', 504.8, 1652.35, 547.2, 0.3071, None),
    ('receding_horizon', 'low', 1790.3, 2268.1, 371.1, 0.253, None),
    ('receding_horizon', 'off', 8073.0, 2415.85, 337.1, 0.2171, None),
    ('heuristic', 'high', 1548.95, 1680.35, 555.15, 0.2446, None),
    ('heuristic', 'off', 5952.35, 2662.5, 291.35, 0.2526, None),
    ('random', 'off', 1869.25, 1237.3, 859.0, 0.3682, None),
]
"""(method, penalty, flown over, observed, map error, wind error, EKF + PF map error) per Fig. 3 point."""
