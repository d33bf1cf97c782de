# The RL evaluation as an experiment (what agents/evaluate.py writes and runs): the shipped learned
# controller against the paper's settings, random actions each generation and a static setting, on
# the 8 test instances of configs/splits.yml (never used in training), 10 paired seeds, the
# 100-generation budget the controller was trained with (reproducible bit for bit).
#   habc-gym experiment configs/experiments/rl_eval.yaml --out runs/rl_eval
#   habc-gym report runs/rl_eval --out runs/rl_eval/report
# The first algorithm is the reference of the report's paired comparisons (Wilcoxon signed-rank,
# rank-biserial r, geo-mean f ratio with a bootstrap interval). The static setting (p_c 0.6,
# p_m 1.0, stag_max 15) is the best of agents/evaluate.py's search over 10 fixed settings on the
# train split; `python agents/evaluate.py` reruns that search, this config and its report.
note: >-
  RL evaluation: learned (HABC-GA+policy:learned) vs paper (HABC-GA) vs random (HABC-GA+random) vs
  static (HABC-GA+static:0.6,1,15); the 8 test instances x 10 seeds, 100 generations.
instances: [A_VA, B_HA, C_SD, D_MD, E_MD, E_HA, F_SD, F_VA]
algorithms: ["HABC-GA+policy:learned", HABC-GA, HABC-GA+random, "HABC-GA+static:0.6,1,15"]
seeds: 10
budget: {generations: 100}
