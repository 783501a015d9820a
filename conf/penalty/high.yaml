# lambda = 5 per believed-burning cell within 40 m.
name: high
over_fire: 5.0
