# agent/q_softmax.yaml: Q-learning with Boltzmann (softmax) selection (docs/methods.md section 3)
defaults:
  - base_q_softmax
  - _self_
name: q_softmax  # option name (fixed)
alpha: 0.1  # learning rate in (0, 1]; docs/giant_swing.md's measured starting point
gamma: 0.95  # discount in [0, 1): a 1-s horizon at the 0.05-s control period; Q in [r_min, r_max] / (1 - gamma)
alpha_schedule: constant  # constant: alpha as above; harmonic: alpha = 1/N[s,a] (sample mean)
tau: 0.1  # temperature > 0: a Q gap of tau is an e-fold preference (rewards in [0, 1])
