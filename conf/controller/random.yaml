# Each decision, each aircraft banks -5 or +5 deg at random.
defaults:
  - base_controller   # the schema of the built-in controllers (wfmon.control.ControllerParams)
  - _self_

kind: random
