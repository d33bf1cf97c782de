# Preset `tuned`: placeholder while the study on the default preset runs.
base: fast
pop_size: 48
p_c: 0.3
p_m: 0.5
elite_power: 2.85
mutation_ratio: 0.25
onlooker_greedy: 0.4
stag_max: 13
restart_candidates: 5
rrt_iterations: 6956
rrt_goal_bias: 0.0
rrt_rewire_factor: 2.7
rrt_medial_share: 0.65
roadmap_noise: 1.25
