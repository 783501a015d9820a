# lambda = 1 per believed-burning cell within 40 m.
name: low
over_fire: 1.0
