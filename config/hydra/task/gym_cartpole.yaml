# The worked example of task=gymnasium: gymnasium's CartPole-v1 (Barto, Sutton and
# Anderson 1983's cart-pole: force +-10 N, 0.02-s Euler steps, +1 per step, terminated
# when |x| > 2.4 m or |theta| > 12 deg, at most 500 steps) on their 162 boxes
# (docs/gymnasium.md says where each number comes from).
defaults:
  - gymnasium
  - _self_

id: CartPole-v1
# gymnasium's observation, in order: cart position, cart velocity, pole angle, pole angular velocity
names: [x, x_dot, theta, theta_dot]
# BSA (1983)'s boxes, 3 x 3 x 6 x 3 = 162: their boundaries as declared edges (theta's are
# not uniform; edges keep BSA's comparisons too: a value on a boundary is in the box above)
observation:
  x: {edges: [-0.8, 0.8]}  # m
  x_dot: {edges: [-0.5, 0.5]}  # m/s
  theta: {edges: [-0.10471975511965978, -0.017453292519943295, 0.0, 0.017453292519943295, 0.10471975511965978]}  # -6, -1, 0, 1, 6 deg in rad (math.radians)
  theta_dot: {edges: [-0.8726646259971648, 0.8726646259971648]}  # -50, 50 deg/s in rad/s
reward_bounds: [0.0, 1.0]  # gymnasium's reward is +1 every step; 0 below it (declared)
success: time_limit        # balanced for the whole episode (CartPole's terminated is the pole falling)
angle: theta               # the metrics' angle: the pole's
