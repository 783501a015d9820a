# lambda = 0.25 per believed-burning cell within 40 m (the DQN's dense penalty front, docs/training.md).
name: lambda0.25
over_fire: 0.25
