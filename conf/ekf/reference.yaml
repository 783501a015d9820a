# The reference implementation's EKF (docs/model.md "EKF belief"). It converges under
# image noise, so the map it keeps is what the reward counts by default
# (`ekf@reward_ekf=reference`); `ekf=reference` makes it the belief EKF too.
q: 0.01
r: 0.25
sigma0: 0.01
mu0: 0.0
mu0_start_block: 1.0
innovation: mean
clip: true
threshold: 0.6
