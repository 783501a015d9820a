# lambda = 2 per believed-burning cell within 40 m (the DQN's dense penalty front, docs/training.md).
name: lambda2
over_fire: 2
