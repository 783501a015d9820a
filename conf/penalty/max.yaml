# lambda = 20 per believed-burning cell within 40 m (the receding horizon's fourth level in Fig. 3).
name: max
over_fire: 20.0
