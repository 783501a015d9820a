# Stochastic wildfire (paper Sec. II-A, Eqs. 1-2; docs/model.md "Wildfire").
size: 100              # rows (north); also the columns unless width is set
cell_m: 10.0           # cell edge (m)
fuel_min: 15           # initial fuel ~ uniform integer in [fuel_min, fuel_max]
fuel_max: 20
burn_rate: 1           # fuel burnt per step
ignition: product      # product: 1 - prod(1 - P B) (paper); additive: min(1, sum P B) (reference)
kernel_norm: 22.0      # P(s, s') = max(0, 1 + sgn(dx) wx + sgn(dy) wy) / (|d|^2 kernel_norm)
wind_max: 0.8          # true wind components ~ U(-wind_max, wind_max)
start_block: 5         # burning block at the centre
pre_steps: 30          # fire steps before the aircraft start
step_s: 2.5            # simulated seconds per fire step
edge_margin: 6         # the episode ends when fire burns within this many cells of the edge
width: 0               # columns (east); 0: size, a square grid (size is then the rows, north)
fuel_map: ""           # a file of each cell's initial fuel (.npy, or .tif with the maps extra); shape (size, width)
wind_field: ""         # a known wind (wx, wy) at each cell added to the drawn wind: .npy (size, width, 2) or module.function(x_m, y_m)
