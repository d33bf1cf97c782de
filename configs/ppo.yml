# PPO hyperparameters (rl-baselines3-zoo format): top-level key = env id, `default` for any other env.
# Read by agents/train.py (habc_gym.rl.train) and by rl-zoo itself:
#   python -m rl_zoo3.train --algo ppo --env HABCGA-v0 --gym-packages habc_gym -conf configs/ppo.yml
# -n, --n-envs, --env-kwargs and -params override. `!!float` because YAML 1.1 reads a bare 5e4 as a
# string; `lin_<x>` decays linearly from x to 0.
HABCGA-v0:
  n_timesteps: !!float 4e5
  policy: MlpPolicy
  n_envs: 2                      # with --vec-env subproc: one process per core
  env_kwargs:
    instances: [train, generated]  # configs/splits.yml's train split and fresh generated maps
    generated: {share: 0.5}      # half the episodes on a new map of one of the six kinds, 200-1000 px
    budget: {checks: 12500000}   # the deterministic cost budget, about 1 s of planning here
    action_set: full             # all seven per-generation knobs
    preset: tuned                # the settings the actions do not set, and the paired reference
    reward: paired               # log(f_tuned / f_agent) on the same map and seed, as a potential
  callback: habc_gym.rl.callbacks.StartAtReference  # the policy starts at tuned's settings: the baseline to beat
  n_steps: 512                   # per env: 1024 transitions (about 8 episodes) per update
  batch_size: 256
  n_epochs: 10
  gamma: 1.0                     # the paired return telescopes only undiscounted
  gae_lambda: 0.95
  learning_rate: !!float 3e-4     # constant: a run stopped early (Ctrl-C or SIGTERM saves the model) is a run trained as planned
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # log_std_init -1.6: std 0.2 in action units around the reference settings
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-1.6)"

default:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 1
