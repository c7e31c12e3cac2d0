# agent/q_egreedy.yaml: Q-learning with epsilon-greedy selection (docs/methods.md section 3)
defaults:
  - base_q_egreedy
  - _self_
name: q_egreedy  # option name (fixed)
alpha: 0.1  # learning rate in (0, 1]; docs/giant_swing.md's measured starting point
gamma: 0.95  # discount in [0, 1): a 1-s horizon at the 0.05-s control period; Q in [r_min, r_max] / (1 - gamma)
alpha_schedule: constant  # constant: alpha as above; harmonic: alpha = 1/N[s,a] (sample mean)
epsilon: 0.1  # probability of a uniformly random action, in [0, 1]
