# A belief filter of your own: each cell is what the cameras last said of it.
# wfmon passes `fire` (the grid); `passive_pf` runs the particle filter beside
# it for its wind estimate, as beside the EKF.
_target_: last_seen_filter.LastSeenFilter
name: last_seen
passive_pf: true
prior: 0.0
