# The example valley (examples/maps/make_valley.py): 120 rows (north) by 160 columns
# (east) of 10 m cells, with a river, a road and an outcrop that do not burn.
defaults:
  - default
  - _self_

size: 120                          # rows
width: 160                         # columns
fuel_min: 1
fuel_max: 20                       # the map's fuel lies in [0, fuel_max]
fuel_map: examples/maps/valley.npy # or valley.tif, with the maps extra (rasterio)
