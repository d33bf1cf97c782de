# The paper's Table 9 (Section 5.7): HABC-GA against the five peers on the 24 instances, 30 runs each,
# 50 s of wall-clock time per run. 24 x 6 x 30 = 4320 runs of 50 s: 60 hours on one worker.
#   habc-gym experiment configs/experiments/table9.yaml --out runs/table9 --workers 1
# --workers 1 is the paper's setting (parallel workers share the machine and make timings noisy);
# --backend ray spreads the runs over a cluster. The peers are re-implementations from their papers'
# descriptions (SPSFA a labelled stand-in); their names are checked by the registry at start.
note: >-
  Table 9: HABC-GA and the five peers, 24 instances, 30 runs, 50 s per run.
instances: [A_MD, A_SD, A_HA, A_VA, B_MD, B_SD, B_HA, B_VA, C_MD, C_SD, C_HA, C_VA,
            D_MD, D_SD, D_HA, D_VA, E_MD, E_SD, E_HA, E_VA, F_MD, F_SD, F_HA, F_VA]
algorithms: [HABC-GA, PSO-MFB, PSO-SA, IAACO, IMOABC, SPSFA]
seeds: 30
budget: {seconds: 50}
