# Any dm_control suite task (lsq.dm_suite.config.DmSuiteTaskConfig): the suite as installed
# (dm-control 1.0.52) fixes the model, physics, start, reward, termination and time limit;
# what is declared here is ours (docs/dm_suite.md).  Name a task and declare its actions
# and state, e.g. task=dm_suite task.domain=cartpole task.task=balance
# "task.actions=[-1.0,0.0,1.0]" "task.observation=[{key: position, index: 1, bins: 6,
# low: -1.0, high: 1.0}]"; dm_pendulum.yaml is the worked example.
defaults:
  - base_dm_suite
  - _self_

name: dm_suite               # task name (selects this schema)
domain: pendulum             # dm_control.suite.load(domain, task): any of suite.TASKS_BY_DOMAIN
task: swingup
actions: null                # discrete values of the action spec: numbers (a one-dimensional spec) or lists of its shape, inside its bounds
observation: null            # the tabular state: a list of {key, index, bins, low, high}: the suite's observation key, its entry (flat index; omitted for a one-entry observation), bins uniform bins of [low, high] (declared: the suite's observations have no bounds)
reward_bounds: [0.0, 1.0]    # [low, high] of one step's reward, low < high (LS-Q and UCB-Q normalise by it; the suite's tolerance rewards lie in [0, 1], lqr's 1 - cost below)
success_reward: 1.0          # a step is at the target when its reward is at least this (the suite's reward is 1 inside a task's goal)
success_steps: 1             # a success: this many such steps in a row (ours)
evaluation_seed: 0           # reset seed of every greedy evaluation episode (ours)
loop_window: 100             # steps the stagnant-loop detector looks back (ours)
loop_max_period: 50          # longest loop period it looks for, in steps (ours)
episode_steps: null          # step limit of an episode (null: the suite's, its time limit over its control timestep)
episodes: 100                # episodes per trial (ours)
random_episodes: 1           # leading episodes of uniformly random actions (the paper's protocol)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes from the evaluation seed's start, evenly spaced (lsq.protocol)
