# HABC-GA with the paper's operators and settings, and changes that make a generation several
# times cheaper, and a polished result (docs/paper.md, docs/performance.md):
#  - a scout restart replaces a stagnant path with ONE new path, not the best of five;
#  - that path is a random shortest path on a medial-axis roadmap built once per problem
#    (habc_gym/init/roadmap.py), not a fresh RRT* run;
#  - RRT* (the initial population) grows from the start and from the goal at once and stops when
#    the two trees meet, and draws 80 % of its samples from the medial axis (corridor centres,
#    doors) instead of uniformly; once 4 RRT* runs have failed (1 px corridors and gaps), the rest
#    of the initial population comes from the roadmap (its shortest path first, then random ones),
#    before "no feasible path" is reported;
#  - the initial population starts from the corridors the objective wants (habc_gym/init/corridor.py):
#    a clearance/length ladder of shortest routes on the roadmap, the 4 best different corridors
#    pulled taut, the best one polished at once; half the roadmap restarts follow a corridor;
#  - under a seconds budget too short to build RRT*'s sampling arrays (a large map), the initial
#    population starts from paths found on a coarsened grid (habc_gym/init/coarse.py);
#  - the returned path is polished once, after the search: centred in the doors it passes (a
#    higher mindis), then relaxed as an elastic band that keeps that clearance and shares its
#    turns among many vertices (habc_gym/operators/polish.py), then loses the vertices whose
#    removal changes f by less than 1e-6, and then those that cost the least f until about one
#    vertex per px of the path's length is left (habc_gym/operators/simplify.py).
# Measured at equal wall time it reaches a lower f than `paper` on every instance (docs/performance.md).
# Only what differs from `paper` is listed (habc_gym.config.preset applies it to `paper`).
restart_candidates: 1
restart_roadmap_share: 1  # every restart from the roadmap, none from RRT*
rrt_bidirectional: true
rrt_medial_share: 0.8
init_attempts: 4
init_fallback: roadmap
init_coarse: true
polish: true
simplify_tolerance: 1.0e-6
vertex_density: 1.0  # about one vertex per px of path length: a path a robot controller can follow
corridor_seeds: 4  # the corridors first
restart_corridor_share: 0.5  # half the roadmap restarts along a corridor
polish_max_vertices: 8000  # long routes (mazes) keep subdividing their sharpest turns
