# HABC-GA with the paper's settings except one: a scout restart replaces a stagnant path with ONE
# new RRT* path instead of the best of five. RRT* runs are most of a generation's cost, so this
# preset runs about twice the generations per second and, measured at equal wall time, reaches a
# lower f on every instance we tried (README "Performance"). Not the paper's Algorithm 7.
pop_size: 20
p_c: 0.6
p_m: 0.8
stag_max: 15
weights: {length: 0.002, safety: 7.65, smoothness: 1.0}
min_clearance: 1.0
min_segment: 0.0
onlooker_metric: worst
restart_candidates: 1
rrt_iterations: 4000
rrt_max_iterations: 64000
rrt_goal_bias: 0.05
rrt_bidirectional: false
