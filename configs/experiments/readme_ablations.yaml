# The README's ablations (Tables 6-8's shape) on both instance sets: HABC-GA and its four ablations,
# 48 instances (the 24 paper ones and their clear twins), 3 seeds, 1 s per run.
# 48 x 5 x 3 = 720 runs, about 8 minutes with 2 workers.
#   habc-gym experiment configs/experiments/readme_ablations.yaml --out /tmp/habc-readme/ablations --workers 2
#   habc-gym report /tmp/habc-readme/ablations --out /tmp/habc-readme/ablations/report
# The paper's protocol is ablations.yaml (50 s x 30 runs, --workers 1).
note: >-
  README ablations (Tables 6-8's shape): HABC-GA, HABC-GA_NG, HABC-GA_WO, HABC-GA_NB, HABC-GA_ND on the
  24 paper instances and the 24 clear ones, 3 seeds, 1 s per run, 2 workers on a shared 2-core machine.
instances: [paper, clear]
algorithms: [HABC-GA, HABC-GA_NG, HABC-GA_WO, HABC-GA_NB, HABC-GA_ND]
seeds: 3
budget: {seconds: 1}
