# The per-cell EKF makes the belief map; a particle filter runs passively on the
# same images ("EKF + PF"), so every episode reports a wind error.
kind: ekf
passive_pf: true
