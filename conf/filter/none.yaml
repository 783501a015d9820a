# No belief map (a passive particle filter can still estimate the wind).
kind: none
passive_pf: false
