# lambda = 0.1 per believed-burning cell within 40 m (the DQN's dense penalty front, docs/training.md).
name: lambda0.1
over_fire: 0.1
