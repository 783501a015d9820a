# Plan `horizon` decisions on the belief held fixed, fly `execute`, re-plan
# (paper Sec. VI): coordinate descent with random restarts, aircraft in turn.
defaults:
  - base_controller   # the schema of the built-in controllers (wfmon.control.ControllerParams)
  - _self_

kind: receding_horizon
receding_horizon:
  horizon: 20
  execute: 5
  restarts: 5
  max_sweeps: 50
  stale_s: 30.0        # a cell last seen this long ago is worth a whole cell
  front_cells: 2       # cells within this many cells of the believed fire are worth covering
  template_stride: 2   # footprints thinned to every 2nd cell in each direction for planning
