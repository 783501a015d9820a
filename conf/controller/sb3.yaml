# A saved Stable-Baselines3 model (trained on the Gymnasium env) as a controller:
# wfmon evaluate controller=sb3 controller.model=PATH.zip (docs/rl.md). Built by its
# _target_ as any plug-in; the model file's bytes are part of the config hash.
_target_: wfmon.envs.sb3.SB3Controller
name: sb3
model: ???             # the .zip the model's save() wrote
algorithm: DQN         # the SB3 class that saved it: DQN, PPO, A2C (QRDQN: sb3-contrib)
image_size: 50         # the env's observation when it trained (dqn.image_size)
view_m: 1000.0
stale_scale_s: 60.0
