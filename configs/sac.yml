# SAC hyperparameters (rl-baselines3-zoo format, read by agents/train.py and
# python -m rl_zoo3.train alike); see configs/ppo.yml for the conventions.
HABCGA-v0:
  n_timesteps: !!float 3e4
  policy: MlpPolicy
  n_envs: 1
  env_kwargs:
    instances: train
    generations: 100
    reward: improvement
  learning_rate: !!float 3e-4
  buffer_size: 100000
  learning_starts: 1000
  batch_size: 256
  tau: 0.005
  gamma: 0.99
  train_freq: 1
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[64, 64])"

default:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 1
