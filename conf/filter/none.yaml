# No belief map (a passive particle filter can still estimate the wind).
defaults:
  - base_filter   # the schema of the built-in filters (wfmon.belief.FilterChoice)
  - _self_

kind: none
passive_pf: false
