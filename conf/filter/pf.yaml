# The particle filter makes the belief map and estimates the wind.
defaults:
  - base_filter   # the schema of the built-in filters (wfmon.belief.FilterChoice)
  - _self_

kind: pf
passive_pf: false
