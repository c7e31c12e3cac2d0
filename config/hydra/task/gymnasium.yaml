# Any registered gymnasium environment (lsq.gym_task.config.GymTaskConfig): gymnasium 1.4.0
# fixes the dynamics, reward, terminated, start and step limit; what is declared here is
# ours (docs/gymnasium.md).  Name an environment and declare its state and reward bounds,
# e.g. task=gymnasium task.id=MountainCar-v0 "task.observation={0: {bins: 10}, 1: {bins:
# 10}}" "task.reward_bounds=[-1,0]"; gym_cartpole.yaml is the worked example.
defaults:
  - base_gymnasium
  - _self_

name: gymnasium              # task name (selects this schema)
id: CartPole-v1              # gymnasium.make(id): any registered environment
actions: null                # discrete values of a Box action space (each a number or a list of its shape); null for a Discrete space (its own actions)
names: []                    # names of the observation's entries, in order (ours; gymnasium names none), usable in observation and angle
observation: null            # the tabular state: variable (index or name) -> {bins, low, high} (uniform; a bound left out is the space's, which must be finite) or {edges} (interior edges)
reward_bounds: null          # [low, high] of one step's reward, low < high (declared: LS-Q and UCB-Q normalise by it)
success: terminated          # a success: terminated (the environment's) or time_limit (the step limit reached without terminating)
angle: null                  # the observation variable the episode metrics read as an angle (null: none)
evaluation_seed: 0           # reset seed of every greedy evaluation episode, a stream of its own (ours)
vectorization: auto          # auto, sync: SyncVectorEnv, one env per trial; vector_entry_point: CartPole-v1's CartPoleVectorEnv by hand
loop_window: 100             # steps the stagnant-loop detector looks back (ours)
loop_max_period: 50          # longest loop period it looks for, in steps (ours)
episode_steps: null          # step limit of an episode (null: the environment's max_episode_steps, its TimeLimit)
episodes: 100                # episodes per trial (ours)
random_episodes: 1           # leading episodes of uniformly random actions (the paper's protocol)
greedy_evaluations: 0        # greedy (no exploration, no learning) episodes from the evaluation seed's start, evenly spaced (lsq.protocol)
