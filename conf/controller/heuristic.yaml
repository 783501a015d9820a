# Steer to the nearest believed-burning cell; with the over-fire penalty on,
# to a point standoff_m short of it (paper Sec. VI).
defaults:
  - base_controller   # the schema of the built-in controllers (wfmon.control.ControllerParams)
  - _self_

kind: heuristic
heuristic:
  standoff_m: 120.0    # used only when penalty.over_fire > 0
  gain: 2.0            # desired bank (rad) per rad of heading error
