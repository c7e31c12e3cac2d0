# agent/ls_q.yaml: LS-Q, our reconstruction (docs/methods.md section 3; every option: docs/ls_q.md)
defaults:
  - base_ls_q
  - _self_
name: ls_q  # option name (fixed)
alpha: 0.1  # learning rate in (0, 1]; docs/giant_swing.md's measured starting point
gamma: 0.95  # discount in [0, 1): a 1-s horizon at the 0.05-s control period; Q in [r_min, r_max] / (1 - gamma)
alpha_schedule: constant  # constant: alpha as above; harmonic: alpha = 1/N[s,a] (sample mean)
normalize: global  # p from Q: reward-implied bounds (global), the state's min/max (per_state), or global width centred on the aspiration level (aspiration)
aspiration: visit_mean  # with normalize=aspiration: visit_mean (sum N Q / sum N over the state's actions) or running (running average of the state's TD targets)
count: visits  # visits: N += 1; discounted: N <- (1 - alpha) N + 1 (keeps exploring)
reference: pool  # LS's reference: the other actions of the state, pooled
table: values  # LS's table: values (a = N p, b = N (1-p)); td_sign / advantage_sign (wins and losses counted from the sign of the TD error / of target - max Q[s])
selection: argmax  # argmax of LS, or softmax: P(a) ~ exp(LS_a / tau)
tau: 0.1  # softmax temperature > 0 on LS in [0, 1] (selection=softmax only)
