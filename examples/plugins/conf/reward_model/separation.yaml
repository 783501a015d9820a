# A reward of your own: built once per episode, called at every decision with the
# per-aircraft terms (wfmon.task.reward.RewardTerms). wfmon passes `reward` and
# `penalty` (the paper's constants) to its constructor.
_target_: separation_reward.SeparationReward
name: separation
separation_weight: 5.0     # newly observed cells lost at zero distance
min_separation_m: 150.0    # no penalty beyond this distance from the nearest other aircraft
