description: The paper's Fig. 3 (sweeps/fig3.yaml) with the out-of-tree frontier planner beside the built-in controllers, at the penalty levels of the heuristic. Run from the repository root with PYTHONPATH=examples/plugins; the episodes already in results/paper/fig3 are kept, so only the frontier planner's fly.
dir: results/paper/fig3
overrides: [seeds=100, filter.passive_pf=true, "hydra.searchpath=[file://examples/plugins/conf]"]
sweeps:
  - {controller: random}
  - {controller: heuristic, penalty: "off,high"}
  - {controller: "receding_horizon,receding_horizon_reward", penalty: "off,low,high,max"}
  - {controller: dqn, filter: "ekf,pf", penalty: "off,lambda0.1,lambda0.25,lambda0.5,low,high"}
  - {controller: dqn_finetune, filter: "ekf,pf", penalty: "off,low,high"}
  - {controller: frontier, penalty: "off,high"}
