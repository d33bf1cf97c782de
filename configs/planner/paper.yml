# HABC-GA as published (Section 5.3, Table 2): found by the paper's L16 Taguchi design.
# Every setting is the declared default (habc_gym.config.PlannerConfig, built from the knobs each
# component declares), so this preset holds none: other presets list only what differs from it.
