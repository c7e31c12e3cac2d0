# agent/ucb_q.yaml: UCB-Q, UCB1-Tuned's index on normalised Q values (docs/methods.md section 3)
defaults:
  - base_ucb_q
  - _self_
name: ucb_q  # option name (fixed)
alpha: 0.1  # learning rate in (0, 1]; docs/giant_swing.md's measured starting point
gamma: 0.95  # discount in [0, 1): a 1-s horizon at the 0.05-s control period; Q in [r_min, r_max] / (1 - gamma)
alpha_schedule: constant  # constant: alpha as above; harmonic: alpha = 1/N[s,a] (sample mean)
normalize: global  # p from Q, as LS-Q's: global, per_state or aspiration (docs/ls_q.md)
aspiration: visit_mean  # with normalize=aspiration: visit_mean or running (docs/ls_q.md)
