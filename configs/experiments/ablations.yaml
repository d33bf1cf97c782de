# The paper's ablations (Tables 6-8, Sections 5.4-5.6): HABC-GA against the four variants with one
# component swapped (NG: ABC's neighbour search as employed phase; WO: a standard GA; NB: random
# mutation as onlooker phase; ND: random new paths as restarts), 24 instances, 30 runs, 50 s.
#   habc-gym experiment configs/experiments/ablations.yaml --out runs/ablations --workers 1
# The report's mean/RPI table holds Tables 6, 7 and 8 at once (compare the columns pairwise).
note: >-
  Tables 6-8: HABC-GA and its ablations HABC-GA_NG, HABC-GA_WO (Table 6), HABC-GA_NB (Table 7),
  HABC-GA_ND (Table 8), 24 instances, 30 runs, 50 s per run.
instances: [A_MD, A_SD, A_HA, A_VA, B_MD, B_SD, B_HA, B_VA, C_MD, C_SD, C_HA, C_VA,
            D_MD, D_SD, D_HA, D_VA, E_MD, E_SD, E_HA, E_VA, F_MD, F_SD, F_HA, F_VA]
algorithms: [HABC-GA, HABC-GA_NG, HABC-GA_WO, HABC-GA_NB, HABC-GA_ND]
seeds: 30
budget: {seconds: 50}
