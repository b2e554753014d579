scenarios: stream
env: UAVPathWide-v0
validation: ''
total_timesteps: 100000
n_envs: 4
subprocess: false
seed: 0
masks: false
acceptance: IE
reward: log_best
budget: 1000
n_control_points: auto
normalize: true
eval_freq: 25000
eval_episodes: 8
checkpoint_freq: 25000
run_dir: /tmp/runs/wide-s0
progress: false
ppo:
  learning_rate: 0.0003
  n_steps: 256
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  net_arch:
  - 64
  - 64
wide:
  refine: true
  acceptance_control: true
  intensity_control: true
  extra_obs: true
  start: line
