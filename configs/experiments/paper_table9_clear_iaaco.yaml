# paper_table9_clear.yaml's IAACO row: the clear set's 24 instances, 5 seeds, 20,000 evaluations
# (one per ant), in its own directory so that it runs beside the other algorithms' (one IAACO run
# costs about as much as the others' together):
#   habc-gym experiment configs/experiments/paper_table9_clear_iaaco.yaml --out results/protocol/paper_table9_clear_iaaco --workers 1 --order seed
note: >-
  The clear set's IAACO row at an equal evaluation budget: 24 instances, 5 seeds, 20,000 objective
  evaluations (ants) per run.
instances: [clear]
algorithms: [IAACO]
seeds: 5
budget: {evaluations: 20000}
