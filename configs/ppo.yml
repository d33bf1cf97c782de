# PPO hyperparameters (rl-baselines3-zoo format): top-level key = env id, `default` for any other env.
# Read by agents/train.py (habc_gym.rl.train); -n, --n-envs, --env-kwargs and -params override.
# `!!float` because YAML 1.1 reads a bare 5e4 as a string; `lin_<x>` decays linearly from x to 0.
HABCGA-v0:
  n_timesteps: !!float 6e4
  policy: MlpPolicy
  n_envs: 4                      # DummyVecEnv: one process, four episodes in flight
  env_kwargs:
    instances: train             # configs/splits.yml; the test split is never trained on
    generations: 100             # one episode = one planner run of 100 generations
    reward: improvement          # (best_{t-1} - best_t) / f0; the return is the relative improvement
  n_steps: 512                   # per env: 2048 transitions (about 20 episodes) per update
  batch_size: 256
  n_epochs: 10
  gamma: 0.95                    # a setting pays off within a few generations; a short horizon cuts variance
  gae_lambda: 0.9
  learning_rate: lin_1e-3
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # log_std_init -1 (std 0.37 in action units): wide exploration keeps drawing stag_max near 1,
  # whose restarts (5 RRT* runs per path) make a generation ~10x slower and the return worse
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-1.0)"

default:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 1
