# A controller of your own: wfmon builds it with Hydra's instantiate, passing the keys
# below (all but `name`) and, by name, what its constructor asks for of `world`,
# `penalty` and `reward`. `name` is what results call it (their controller column).
_target_: frontier_planner.FrontierPlanner
name: frontier
stale_cap_s: 60.0      # a front cell unseen this long is worth the most
travel_weight: 1.0     # seconds of staleness one second of flight costs
separation_m: 250.0    # aircraft pick front cells at least this far apart
standoff_m: 60.0       # with the over-fire penalty on: aim this far outside the front
arrive_m: 40.0         # re-plan when an aircraft gets this close to its cell
replan_s: 5.0          # re-plan at least this often
gain: 2.0              # desired bank (rad) per rad of heading error
