# task/bandit.yaml: a K-armed Bernoulli bandit (docs/methods.md section 2)
defaults:
  - base_bandit
  - _self_
probs: [0.6, 0.4]  # arm win probabilities, the 2-armed problem of LS's bandit literature
prior: fixed  # fixed: use probs; uniform: each run draws its K probs i.i.d. U(0, 1) (Bayesian regret)
arms: 2  # K when prior=uniform; with prior=fixed, K = len(probs)
horizon: 10000  # pulls per run
checkpoints: 100  # evenly spaced steps at which metrics are recorded; the last is the horizon
