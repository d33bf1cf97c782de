# paper_table9.yaml on the clear set: the same 24 start/goal pairs moved to pixels with clearance
# >= 5 px (configs/instances_clear.yml; the paper's instances keep some endpoints 2 px from an
# obstacle, which caps every path's mindis there), 5 seeds, 20,000 evaluations per run. IAACO's
# row is paper_table9_clear_iaaco.yaml (its own directory, as for paper_table9):
#   habc-gym experiment configs/experiments/paper_table9_clear.yaml --out results/protocol/paper_table9_clear --workers 1 --order seed
#   habc-gym report results/protocol/paper_table9_clear results/protocol/paper_table9_clear_iaaco --out results/table9_clear
note: >-
  Table 9 at an equal evaluation budget on the clear set (endpoints with clearance >= 5 px):
  HABC-GA (paper preset), the peers but IAACO and RRT*, 24 instances, 5 seeds, 20,000 evaluations per run.
instances: [clear]
algorithms: [HABC-GA, PSO-MFB, PSO-SA, IMOABC, SPSFA, "RRT*"]
seeds: 5
budget: {evaluations: 20000}
