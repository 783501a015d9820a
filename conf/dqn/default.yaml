# The Q-network and its input (docs/model.md "DQN controller"). The reference uses a
# 3 x 100 x 100 image, 64-filter convolutions and a 500-unit dense layer
# (443 ms per batch-32 update here, ~13 h per million samples). This keeps the
# 1 km view at 20 m per pixel and narrows the layers: 19 ms per update and
# 2.2 ms per training sample, ~36 min per million samples (measured:
# `wfmon bench --only dqn_update --only train_sample`). That it learns: the
# training curves in results/policies/ (docs/reproducing.md, "The six earlier policies").
image_size: 50          # pixels per side of the relative belief image
view_m: 1000.0          # side of the view centred on the aircraft
stale_scale_s: 60.0     # time-since-seen channel saturates here
conv_filters: 16
conv_layers: 3          # conv 3x3 + max-pool 2, each
image_dense: 128
scalar_dense: 64        # two layers on the five scalars
head_dense: 128         # two layers after the concatenation
ever_source: reward     # third channel, ever believed burning: the reward EKF's map (the cells the
                        # penalty counts; the reference's), or belief: the controller's own filter's
others: nearest         # the other aircraft: nearest (the five scalars, the paper's) or channel (the same
                        # scalars and a fourth image channel marking every aircraft in the view)
