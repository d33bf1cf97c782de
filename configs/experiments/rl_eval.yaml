# The RL evaluation as an experiment (the test-split half of what agents/evaluate.py writes and
# runs): the shipped learned controller against the paper's settings, the tuned and fast presets
# and random actions of the same action set over the learned policy's preset, on the 8 test
# instances of configs/splits.yml (never used in training), 10 paired seeds, at the checks budget
# the controller was trained with (12.5 M weighted segment checks, about 1 s here; reproducible
# bit for bit).
#   habc-gym experiment configs/experiments/rl_eval.yaml --out runs/rl_eval
#   habc-gym report runs/rl_eval --out runs/rl_eval/report
# The first algorithm is the reference of the report's paired comparisons (Wilcoxon signed-rank,
# rank-biserial r, geo-mean f ratio with a bootstrap interval). `python agents/evaluate.py
# --generated 12` adds 12 unseen generated maps to the same comparison.
note: >-
  RL evaluation: learned (HABC-GA+policy:learned) vs paper (HABC-GA) vs tuned (HABC-GA:tuned) vs fast
  (HABC-GA:fast) vs random (HABC-GA+random:full:tuned); the 8 test instances x 10 seeds, 12.5 M checks.
instances: [A_VA, B_HA, C_SD, D_MD, E_MD, E_HA, F_SD, F_VA]
algorithms: ["HABC-GA+policy:learned", HABC-GA, "HABC-GA:tuned", "HABC-GA:fast", "HABC-GA+random:full:tuned"]
seeds: 10
budget: {checks: 12500000}
