# lambda = 0.5 per believed-burning cell within 40 m (the DQN's dense penalty front, docs/training.md).
name: lambda0.5
over_fire: 0.5
