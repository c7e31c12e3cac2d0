# The giant-swing task (lsq.swing.config.GiantSwingTaskConfig); sources in docs/giant_swing.md.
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
bar_damping: 0.001           # N m s/rad, hands on the bar; docs/giant_swing.md, the search's pick (docs)
joint_damping: 0.0           # N m s/rad, shoulder and hip; docs/giant_swing.md, the search's pick (docs)
servo_kp: 2.0                # N m/rad, position-servo gain; docs/giant_swing.md starting point
servo_kv: 0.05               # N m s/rad, servo velocity gain; docs/giant_swing.md starting point
servo_torque_limit: 1.3      # N m, hobby-servo limit (0.4-1.5 N m); the search's fifth-pass pick (docs: search)
timestep: 0.0125             # s, physics step (RK4): 4 substeps of the control period; the timestep study's pick (docs)
integrator: RK4              # MuJoCo integrator (RK4 | implicitfast | implicit | Euler); implicitfast 5 ms is not converged
control_period: 0.05         # s, one action held per period; the search's third pass (0.1: docs/giant_swing.md)
shoulder_targets_deg: [-60.0, 0.0, 60.0]   # shoulder servo targets of the 3 x 3 action grid
hip_targets_deg: [-90.0, 0.0, 45.0]        # hip servo targets of the 3 x 3 action grid
reward: height               # height: (z_toe + L) / 2L (paper); rotation: forward progress
state_angle: toe             # the angle the state's bins and sign are of: toe (bar-to-toe line: the swing phase) | hands (hinge on the bar)
bar_angle_bins: 12           # uniform bins of the bar angle; paper's coarse state (docs/methods.md section 3)
velocity_sign: true          # add the sign of the bar velocity to the state
bar_speed_edges: []          # rad/s, increasing: speed classes of the state's angle rate (empty: none)
include_posture: false       # add the current posture (last action) to the state; off: the search's third pass
episode_steps: 1000          # control steps per episode; initial state restored (paper)
episodes: 100                # episodes per trial; every curve has reached its plateau by 100 (docs)
random_episodes: 1           # leading episodes of uniformly random actions (paper)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes, evenly spaced, the last at the end
