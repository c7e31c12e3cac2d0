# giant_swing_hard: the giant-swing domain as it was before its recalibration (every
# value as shipped until then), kept so that its verdicts stay reproducible: in it epsilon-greedy
# Q-learning does not learn a sustained giant swing (docs/giant_swing.md). Run it with
# task=giant_swing_hard; every field is listed, so later changes of the defaults leave it as is.
defaults:
  - base_giant_swing
  - _self_

name: giant_swing            # task name (selects this schema)
arm_length: 0.12             # m, hands to shoulder; docs/giant_swing.md starting point
torso_length: 0.13           # m, shoulder to hip; docs/giant_swing.md starting point
leg_length: 0.15             # m, hip to toes; docs/giant_swing.md starting point
arm_mass: 0.15               # kg; docs/giant_swing.md starting point (robot 1.0 kg in all)
torso_mass: 0.5              # kg; docs/giant_swing.md starting point
leg_mass: 0.35               # kg; docs/giant_swing.md starting point
bar_damping: 0.002           # N m s/rad, hands on the bar; recalibrated from 0.001 (docs)
joint_damping: 0.005         # N m s/rad, shoulder and hip (servo gearing); recalibrated from 0
servo_kp: 2.0                # N m/rad, position-servo gain; docs/giant_swing.md starting point
servo_kv: 0.05               # N m s/rad, servo velocity gain; docs/giant_swing.md starting point
servo_torque_limit: 0.4      # N m, hobby-servo torque limit (forcerange); docs/giant_swing.md
timestep: 0.005              # s, physics step (implicitfast, <= 5 ms); docs/giant_swing.md
integrator: implicitfast     # MuJoCo integrator (implicitfast | RK4 | implicit | Euler)
control_period: 0.1          # s, one action held per period; docs/giant_swing.md, paper's robot
shoulder_targets_deg: [-60.0, 0.0, 60.0]   # shoulder servo targets of the 3 x 3 action grid
hip_targets_deg: [-90.0, 0.0, 45.0]        # hip servo targets of the 3 x 3 action grid
reward: height               # height: (z_toe + L) / 2L (paper); rotation: forward progress
state_angle: hands           # the angle the state's bins and sign are of: hands (hinge on the bar) | toe (bar-to-toe line)
bar_angle_bins: 12           # uniform bins of the bar angle; paper's coarse state (docs/methods.md section 3)
velocity_sign: true          # add the sign of the bar velocity to the state
bar_speed_edges: []          # rad/s, increasing: speed classes of the state's angle rate (empty: none)
include_posture: true        # add the current posture (last action) to the state
episode_steps: 1000          # control steps per episode; initial state restored (paper)
episodes: 100                # episodes per trial; every curve has reached its plateau by 100 (docs)
random_episodes: 1           # leading episodes of uniformly random actions (paper)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes, evenly spaced, the last at the end
