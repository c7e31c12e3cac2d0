# The worked example of task=dm_suite: dm_control's pendulum swingup as installed (a 0.5-m
# pole with a 1-kg tip, hinge damping 0.1, torque motor of ctrlrange [-1, 1] N m, too weak
# to lift the pole directly; 0.02-s steps, 20-s episodes of 1000 steps; every episode
# from an angle uniform in [-pi, pi); reward 1 while the pole is within 8 degrees of
# upright, else 0) on a declared grid (docs/dm_suite.md says where each number comes from).
defaults:
  - dm_suite
  - _self_

domain: pendulum
task: swingup
actions: [-1.0, 0.0, 1.0]    # N m: the motor's bounds and rest (its action spec is [-1, 1])
# the suite's observations: orientation = (cos, sin) of the pole angle from upright (the
# pole frame's zz, xz), velocity = its angular velocity (rad/s); 8 x 8 x 6 = 384 states
observation:
  - {key: orientation, index: 0, bins: 8, low: -1.0, high: 1.0}  # cos: 1 upright, -1 hanging
  - {key: orientation, index: 1, bins: 8, low: -1.0, high: 1.0}  # sin: the side it leans to
  - {key: velocity, bins: 6, low: -9.0, high: 9.0}  # rad/s: a fall from upright reaches sqrt(4 g / l) = 8.9
reward_bounds: [0.0, 1.0]    # the suite's sparse reward: 0 or 1
success_reward: 1.0          # at the target: the suite's reward of 1, the pole within 8 degrees of upright
# success: held there for 1 s (swung up and balanced); a start near upright falls out of
# it within half a second under random torques (docs/dm_suite.md)
success_steps: 50
# the stagnant-loop detector: 4 s and 2 s (the hanging pole's small swings take 1.4 s)
loop_window: 200
loop_max_period: 100
