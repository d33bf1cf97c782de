# A quick experiment (a few minutes on two cores): one instance per map, the algorithms that the
# registry knows today, a generation budget (reproducible bit for bit).
#   habc-gym experiment configs/experiments/quick.yaml --out runs/quick
#   habc-gym report runs/quick --out runs/quick/report
# Add any registered name to `algorithms:` (habc_gym/algorithms.py: ablations HABC-GA_NG/_WO/_NB/_ND,
# the peers PSO-MFB, PSO-SA, IAACO, IMOABC, SPSFA, RRT*, OMPL-*) once it is available; the names are
# checked by the registry when the experiment starts.
note: >-
  Quick experiment: six instances (one per map), HABC-GA under the paper and fast presets and under
  fixed low p_c/p_m with an early restart, 5 seeds, 40 generations.
instances: [A_MD, B_HA, C_SD, D_VA, E_MD, F_HA]
algorithms: [HABC-GA, "HABC-GA:fast", "HABC-GA+static:0.3,0.3,5"]
seeds: 5
budget: {generations: 40}
