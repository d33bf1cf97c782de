# Preset `tuned`: the best static setting found by Optuna's TPE around the default preset `fast`
# (habc_gym.rl.tune, agents/tune.py); held out against it: docs/agents.md, "Tuned" and "Headroom".
# command: python agents/tune.py --split train --generated 6 --seeds 2 --budget checks=12500000 --trials 200 --timeout 24 --sampler-seed 0 --workers 2 --out logs/tune/fast
# budget: checks=12500000; instances (22): A_MD A_SD A_HA B_MD B_SD B_VA C_MD C_HA C_VA D_SD D_HA D_VA E_SD E_VA F_MD F_HA gen-irregular-449-800000 gen-street-490-800001 gen-forest-363-800002 gen-indoor-740-800003 gen-maze-613-800004 gen-slam-833-800005
# seeds: 1000 1001; sampler: TPESampler(seed=0, multivariate=True)
# searched: p_c, p_m, elite_power, onlooker_greedy, stag_max, restart_roadmap_share, restart_candidates, mutation_ratio, onlooker_metric, pop_size, rrt_iterations, rrt_goal_bias, rrt_rewire_factor, rrt_bidirectional, rrt_medial_share, roadmap_noise, corridor_seeds, corridor_levels, restart_corridor_share
# objective: geo-mean over (instance, seed) of f / f(fast), same budget and seed; lower is better
# trials: 43; best value 0.9984 (trial 39)
base: fast
pop_size: 10
p_c: 0.2
p_m: 0.7
elite_power: 1.85
mutation_ratio: 0.75
onlooker_metric: literal
onlooker_greedy: 0.1
stag_max: 46
restart_candidates: 2
rrt_iterations: 611
rrt_goal_bias: 0.04
rrt_rewire_factor: 0.05
rrt_bidirectional: false
rrt_medial_share: 0.75
roadmap_noise: 1.45
corridor_seeds: 9
corridor_levels: 29
restart_corridor_share: 0.1
