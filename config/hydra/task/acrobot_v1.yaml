# Gymnasium's Acrobot-v1 (lsq.acrobot_v1.config.AcrobotV1TaskConfig): Sutton and Barto's
# acrobot as gymnasium 1.4.0 ships it (dynamics, reward, goal, start); what is ours is
# the tabular state and the protocol (docs/acrobot_v1.md).
defaults:
  - base_acrobot_v1
  - _self_

name: acrobot_v1             # task name (selects this schema)
torques: [-1.0, 0.0, 1.0]    # elbow torque of each discrete action (N m): gymnasium's AVAIL_TORQUE
theta1_bins: 6               # uniform bins of theta1 on [-pi, pi) (ours; Sutton 1996's 6 intervals)
theta2_bins: 6               # uniform bins of theta2 on [-pi, pi) (ours; Sutton 1996's 6 intervals)
dtheta1_bins: 6              # uniform bins of dtheta1 on gymnasium's [-4 pi, 4 pi] (ours; Sutton 1996's 6)
dtheta2_bins: 6              # uniform bins of dtheta2 on gymnasium's [-9 pi, 9 pi] (ours; Sutton 1996's 6)
loop_window: 100             # control steps (20 s at gymnasium's dt = 0.2 s) the stagnant-loop detector looks back (ours)
loop_max_period: 50          # longest loop period it looks for (10 s; the hanging normal modes take 3.3 s and 2.2 s) (ours)
episode_steps: 500           # step limit of an episode: gymnasium's TimeLimit (max_episode_steps of Acrobot-v1)
episodes: 100                # episodes per trial (ours)
random_episodes: 1           # leading episodes of uniformly random actions (the paper's protocol)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes from rest, evenly spaced, the last at the end (lsq.protocol)
