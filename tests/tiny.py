"""The tiny training config the training tests share: a 16-pixel network, a few hundred samples."""

TINY = ["train.learning_starts=64", "train.envs=2", "train.replay_size=2000", "train.batch_size=8",
        "train.train_every=4", "train.target_sync=20", "dqn.image_size=16", "dqn.conv_filters=4",
        "dqn.conv_layers=2", "dqn.image_dense=16", "dqn.scalar_dense=8", "dqn.head_dense=16", "time_limit_s=20",
        "train.eps_decay_samples=100"]


def dirs(tmp_path, name="tiny"):
    return [f"train.name={name}", f"train.run_dir={tmp_path / 'runs'}", f"train.policy_dir={tmp_path / 'policies'}"]
