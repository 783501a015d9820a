# No penalty for flying over the fire (lambda = 0).
name: "off"
over_fire: 0.0
