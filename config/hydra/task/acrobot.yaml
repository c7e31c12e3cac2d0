# dm_control's acrobot (lsq.acrobot.config.AcrobotTaskConfig): the suite's model, physics
# and reward as shipped; what is ours is below (docs/acrobot.md).
defaults:
  - base_acrobot
  - _self_

name: acrobot                # task name (selects this schema)
suite_task: swingup          # the suite's reward: swingup (dense tolerance) | swingup_sparse (1 in the target)
torques: [-1.0, 0.0, 1.0]    # discrete elbow controls in the actuator's ctrlrange [-1, 1] (gear 2)
shoulder_bins: 12            # uniform bins of the upper arm's angle from hanging
elbow_bins: 12               # uniform bins of the elbow angle
velocity_sign: true          # add the signs of both angular velocities to the state
initial_state: hanging       # hanging still (paper) | random (the suite's uniform angles)
success_time: 0.03           # s (3 steps) the tip stays inside the target sphere (r = 0.2 m): a success (docs)
loop_window: 600             # control steps (6 s) the stagnant-loop detector looks back
loop_max_period: 300         # longest loop period it looks for (3 s; the swing's is about 2-3 s)
episode_steps: 1000          # control steps per episode: the suite's 10-s episode (paper's 1000)
episodes: 100                # episodes per trial
random_episodes: 1           # leading episodes of uniformly random actions (paper)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes, evenly spaced, the last at the end
