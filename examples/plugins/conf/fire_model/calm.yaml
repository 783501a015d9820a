# A fire model of your own: called (params, rng) at each episode's start.
_target_: calm_fire.calm_fire
wind_scale: 0.25
patch_cells: 9
