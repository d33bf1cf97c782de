# HABC-GA as published (Section 5.3, Table 2): found by the paper's L16 Taguchi design.
pop_size: 20
p_c: 0.6
p_m: 0.8
stag_max: 15
weights: {length: 0.002, safety: 7.65, smoothness: 1.0}
min_clearance: 1.0
min_segment: 0.0
onlooker_metric: worst
restart_candidates: 5
restart_source: rrt
rrt_iterations: 4000
rrt_max_iterations: 64000
rrt_goal_bias: 0.05
rrt_bidirectional: false
rrt_medial_share: 0.0
init_fallback: none
polish: false
simplify_tolerance: 0.0
