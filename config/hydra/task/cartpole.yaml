# dm_control's cartpole swing-up (lsq.cartpole.config.CartpoleTaskConfig): the suite's
# model, physics, start and swingup reward as shipped; what is ours is below (docs/cartpole.md).
defaults:
  - base_cartpole
  - _self_

name: cartpole               # task name (selects this schema)
forces: [-1.0, 0.0, 1.0]     # ours: discrete slide-motor controls in the actuator's ctrlrange [-1, 1] (gear 10: +-10 N)
angle_bins: 12               # ours: uniform bins of the pole angle from hanging, wrapped onto [-pi, pi)
position_bins: 5             # ours: uniform bins of the cart position over the rail, the slider's range [-1.8, 1.8] m
velocity_sign: true          # ours: add the signs of the cart's and the pole's velocities to the state
initial_state: suite         # suite: the suite's swing-up start (Balance.initialize_episode) | hanging: its mean, still
success_time: 0.01           # ours: s (1 step) inside the suite's sparse goal (|x| <= 0.25 m, cos q >= 0.995): a success
loop_window: 600             # ours: control steps (6 s) the stagnant-loop detector looks back (the dm acrobot's)
loop_max_period: 300         # ours: longest loop period it looks for (3 s; the hanging pole's period is about 1.6 s)
episode_steps: 1000          # the suite's 10-s episode at its 0.01-s control step (one physics step)
episodes: 100                # ours: episodes per trial
random_episodes: 1           # ours: leading episodes of uniformly random actions (the paper's protocol)
greedy_evaluations: 0        # ours: greedy (no exploration, no learning) episodes, evenly spaced, the last at the end
