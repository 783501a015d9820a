# The example valley with its up-valley wind field added to each episode's drawn
# wind (examples/maps/make_valley.py, valley_wind): 0.5 east along the valley's
# middle, falling off to 0 on its sides.
defaults:
  - valley
  - _self_

wind_max: 0.5                          # the drawn part; with the field, at most 1.0 east
wind_field: examples/maps/valley_wind.npy
