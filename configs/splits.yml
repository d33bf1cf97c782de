# Train/test split of the paper's 24 instances (configs/instances.yml) for learned parameter control.
# Read by habc_gym.envs.splits.get_split; gym.make("HABCGA-v0", instances="train") uses it.
#
# test: 8 instances, never used in training. Every map has at least one instance on each side
# (maps A-D: 3 train / 1 test; maps E, F: 2 / 2) and every direction has exactly two test
# instances (MD: D, E; SD: C, F; HA: B, E; VA: A, F).
# "paper" (every instance, in Table 1's order: the set experiment configs call paper too) is built in
# and not listed here.
splits:
  train: [A_MD, A_SD, A_HA, B_MD, B_SD, B_VA, C_MD, C_HA, C_VA, D_SD, D_HA, D_VA, E_SD, E_VA, F_MD, F_HA]
  test: [A_VA, B_HA, C_SD, D_MD, E_MD, E_HA, F_SD, F_VA]
