# The policies committed before train=paper (penalty off: 200,000 samples from
# scratch; low and high fine-tuned from it), kept as an ablation: their episodes
# are controller "dqn_finetune" (docs/claims.md).
defaults:
  - dqn
  - _self_

label: finetune
policy: results/policies/finetune/dqn_${filter.kind}_${penalty.name}.pt
