# A2C hyperparameters (rl-baselines3-zoo format, read by agents/train.py and
# python -m rl_zoo3.train alike); see configs/ppo.yml for the conventions.
HABCGA-v0:
  n_timesteps: !!float 5e4
  policy: MlpPolicy
  n_envs: 4
  env_kwargs:
    instances: train
    generations: 100
    reward: improvement
  n_steps: 32                    # per env: 128 transitions per update
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: lin_7e-4
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  normalize_advantage: true
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), activation_fn=nn.Tanh, log_std_init=-0.5)"

default:
  n_timesteps: !!float 1e5
  policy: MlpPolicy
  n_envs: 1
