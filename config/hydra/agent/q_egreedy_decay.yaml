# agent/q_egreedy_decay: epsilon-greedy Q-learning whose epsilon in a state decays with the
# state's visits, epsilon * k / (k + visits) (lsq.td.agents.QDecayingEpsilon); the worked
# example of docs/design.md, "How to add an agent"
defaults:
  - base_q_egreedy_decay
  - _self_
name: q_egreedy_decay  # option name (fixed)
alpha: 0.1  # learning rate in (0, 1]; as q_egreedy
gamma: 0.95  # discount in [0, 1); as q_egreedy
alpha_schedule: constant  # constant: alpha as above; harmonic: alpha = 1/N[s,a] (sample mean)
epsilon: 0.1  # probability of a uniformly random action in an unvisited state, in [0, 1]
decay_visits: 100.0  # k > 0: the visits of a state after which its epsilon halves
