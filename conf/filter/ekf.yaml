# The per-cell EKF makes the belief map; a particle filter runs passively on the
# same images ("EKF + PF"), so every episode reports a wind error.
defaults:
  - base_filter   # the schema of the built-in filters (wfmon.belief.FilterChoice)
  - _self_

kind: ekf
passive_pf: true
