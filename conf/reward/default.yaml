# r = N_new - proximity_weight exp(-rho / proximity_scale_m) - lambda C_over (docs/model.md "Reward").
proximity_weight: 1.5
proximity_scale_m: 100.0
over_radius_m: 40.0       # C_over: cells ever believed burning within this distance
