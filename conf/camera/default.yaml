# Four pinhole cameras per aircraft (paper Sec. II-C; docs/model.md "Cameras").
roll_deg: [-40.0, -13.0, 13.0, 40.0]   # phi_c, positive to the right
tilt_deg: 30.0                         # theta_c, positive forward
focal_mm: 50.0
film_width_mm: 36.0                    # along camera x
film_height_mm: 24.0
pixels_x: 30
pixels_y: 20
range_m: 300.0                         # ground points farther than this (horizontal) are not seen
error_rate: 0.10                       # probability that an observed bit is flipped
