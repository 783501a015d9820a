# The particle filter makes the belief map and estimates the wind.
kind: pf
passive_pf: false
