# What the pipeline runs: experiments as data (see config/README.md for every key).
#
# An experiment compares its conditions on each of its problems.  A problem and a
# condition are each a name and a list of Hydra overrides of the trial config
# (config/hydra/trial.yaml and its groups task/ and agent/).  Add a condition by adding
# one line; `make reproduce` simulates it and puts it in the statistics, figures and
# report.  Sizes per scale: `snakemake --config scale=smoke` (smoke | quick | paper).

scale: paper

experiments:
  bandit:
    description: >-
      The Bernoulli bandit problems of LS's literature: 2-armed problems and Auer et al.'s
      10-armed (0.9, 0.8 x 9), every agent of docs/methods.md section 2.
    analysis: bandit
    seed: 20130101
    target: ls
    batch: all  # one job per condition simulates every problem (see config/README.md)
    trial: [task=bandit]
    problems:
      p0.6-0.4: ["task.probs=[0.6,0.4]"]
      p0.9-0.8: ["task.probs=[0.9,0.8]"]
      p0.55-0.45: ["task.probs=[0.55,0.45]"]
      p0.2-0.1: ["task.probs=[0.2,0.1]"]
      k10-0.9-0.8: ["task.probs=[0.9,0.8,0.8,0.8,0.8,0.8,0.8,0.8,0.8,0.8]"]
    conditions:
      ls: [agent=ls]
      ucb1_tuned: [agent=ucb1_tuned]
      thompson: [agent=thompson]
      eps_0.01: [agent=epsilon_greedy, agent.epsilon=0.01]
      eps_0.05: [agent=epsilon_greedy, agent.epsilon=0.05]
      eps_0.1: [agent=epsilon_greedy, agent.epsilon=0.1]
      eps_decaying: [agent=epsilon_greedy, agent.schedule=decaying]
      q_bandit: [agent=q_bandit]
    scales:
      smoke: {trials: 24, chunk: 24, trial: [task.horizon=400, task.checkpoints=20]}
      quick: {trials: 100, chunk: 100, trial: [task.horizon=2000, task.checkpoints=50], stack: true}
      paper: {trials: 1000, chunk: 1000}  # a job per condition: eight start-ups, not sixteen

  bandit_grid:
    description: >-
      Where LS wins and where it loses: every 2-armed problem p1 > p2 with both in
      0.05, 0.15, ..., 0.95; LS against UCB1-Tuned, horizon 1000.
    analysis: bandit_grid
    seed: 20130102
    target: ls
    batch: all
    trial: [task=bandit, task.horizon=1000, task.checkpoints=20]
    sweep:
      task.probs: [
        [0.15, 0.05], [0.25, 0.05], [0.25, 0.15], [0.35, 0.05], [0.35, 0.15], [0.35, 0.25],
        [0.45, 0.05], [0.45, 0.15], [0.45, 0.25], [0.45, 0.35], [0.55, 0.05], [0.55, 0.15],
        [0.55, 0.25], [0.55, 0.35], [0.55, 0.45], [0.65, 0.05], [0.65, 0.15], [0.65, 0.25],
        [0.65, 0.35], [0.65, 0.45], [0.65, 0.55], [0.75, 0.05], [0.75, 0.15], [0.75, 0.25],
        [0.75, 0.35], [0.75, 0.45], [0.75, 0.55], [0.75, 0.65], [0.85, 0.05], [0.85, 0.15],
        [0.85, 0.25], [0.85, 0.35], [0.85, 0.45], [0.85, 0.55], [0.85, 0.65], [0.85, 0.75],
        [0.95, 0.05], [0.95, 0.15], [0.95, 0.25], [0.95, 0.35], [0.95, 0.45], [0.95, 0.55],
        [0.95, 0.65], [0.95, 0.75], [0.95, 0.85]]
    conditions:
      ls: [agent=ls]
      ucb1_tuned: [agent=ucb1_tuned]
      ls_aspiration: [agent=ls, agent.aspiration=mean]  # LS's neutral point at the mean reward so far (docs/ls_q.md); claim 1 stays on ls
    scales:
      smoke:
        trials: 20
        chunk: 20
        trial: [task.horizon=200, task.checkpoints=4]
        problems: [probs0.25-0.15, probs0.55-0.45, probs0.95-0.05, probs0.85-0.75]
      quick: {trials: 50, chunk: 50, stack: true}
      paper: {trials: 300, chunk: 300}

  bandit_random:
    description: >-
      Bayesian regret: each run draws its arm probabilities i.i.d. uniform(0, 1), so the
      comparison is averaged over problems rather than resting on hand-picked ones.
    analysis: bandit
    seed: 20130103
    target: ls
    batch: all
    trial: [task=bandit, task.prior=uniform]
    problems:
      uniform-k2: [task.arms=2]
      uniform-k10: [task.arms=10]
    conditions:
      ls: [agent=ls]
      ucb1_tuned: [agent=ucb1_tuned]
      thompson: [agent=thompson]
    scales:
      smoke: {trials: 24, chunk: 24, trial: [task.horizon=400, task.checkpoints=20]}
      quick: {trials: 100, chunk: 100, trial: [task.horizon=2000, task.checkpoints=50], stack: true}
      paper: {trials: 1000, chunk: 1000}

  swing:
    description: >-
      The paper's main experiment (its Fig. 4): each agent learns the giant swing from
      hanging still, 1000-step episodes, the first one uniformly random.
    analysis: swing
    seed: 20130201
    # both LS-Qs are compared with every other condition (tests.csv; Holm per problem and
    # metric over both targets' tests): the default (claims 2, 3) and the tuned one
    target: [ls_q, ls_q_tuned]
    # criterion 5 of the domain's calibration ("epsilon-greedy Q-learning with parameters
    # tuned on tuning seeds", docs/giant_swing.md) is judged on this condition's own
    # trials here (tuned on swing_tuning's seed, run on this one, which no calibration
    # search ran; docs/giant_swing.md)
    calibration_agent: q_egreedy_tuned
    # two greedy evaluation episodes, halfway and at the end (claim 3's second measure)
    trial: [task=giant_swing, task.greedy_evaluations=2]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
      # each agent's configuration selected by swing_tuning (its own seed), on this seed
      q_egreedy_tuned: {tuned: swing_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: swing_tuning, group: q_softmax}
      ls_q_tuned: {tuned: swing_tuning, group: ls_q}
      ucb_q_tuned: {tuned: swing_tuning, group: ucb_q}
    scales:
      smoke: {trials: 4, chunk: 4, trial: [task.episodes=4, task.episode_steps=200]}
      # quick scale, everything included, is budgeted at 5 min on 2 cores: a look at the
      # whole pipeline, not a result (docs/performance.md); `stack`: two jobs, the untuned
      # and the tuned conditions (the same numbers as eight, six fewer start-ups)
      quick: {trials: 8, chunk: 8, trial: [task.episodes=6], stack: true}
      # 26 trials (the paper ran 100), sized by the robustness studies' rule, declared
      # before the run: power >= 0.8 to detect a difference of 0.8 SD of a difference
      # between two trials after Holm over the 13 tests of each (problem, metric): python
      # -m lsq.analysis.power --effect 0.8 --tests 13 --unpaired (docs/design.md, "How
      # many trials"); stacked, the untuned four in one engine and the tuned four in
      # another: separate / stacked 1.17-1.22 at 26 trials per condition
      # (docs/performance.md, "Stacked conditions at paper scale")
      paper: {trials: 26, chunk: 26, stack: true}

  swing_tuning:
    description: >-
      Equal tuning: every agent tries six configurations on tuning trials (a seed no
      evaluation experiment uses); the selection rule below is fixed before the run, and
      each agent's choice runs in the main experiment beside its defaults.
    analysis: swing_tuning
    seed: 20130290
    trial: [task=giant_swing, task.episodes=40]
    tuning:
      # the rule, declared before anything runs: the best mean learning reward (mean
      # reward over the learning episodes, a summary of lsq.analysis.stats) over the tuning trials
      select: &tuning_rule {metric: learning_reward}
      # every group's candidates in one job and one engine (lsq.td.learn.run_chunks),
      # sharing its per-step overhead: 240 trials at paper scale (a 60-trial job of one
      # group paid 46-58 us per trial-step; docs/performance.md)
      stack: all
      # every task's equal tuning tries these candidates (the YAML anchor: one list)
      groups: &tuning_groups
        q_egreedy:
          base: [agent=q_egreedy]
          grid: {agent.epsilon: [0.05, 0.1, 0.2], agent.alpha: [0.1, 0.3]}
        q_softmax:
          base: [agent=q_softmax]
          grid: {agent.tau: [0.03, 0.1, 0.3], agent.alpha: [0.1, 0.3]}
        ls_q:
          # three readings of LS-Q (docs/ls_q.md): docs/methods.md's global normalisation, the
          # reference point at the state's visit-weighted mean value, the TD-sign table
          base: [agent=ls_q]
          candidates:
            global_alpha0.1: [agent.alpha=0.1]
            global_alpha0.3: [agent.alpha=0.3]
            aspiration_alpha0.1: [agent.normalize=aspiration, agent.alpha=0.1]
            aspiration_alpha0.3: [agent.normalize=aspiration, agent.alpha=0.3]
            td_sign_alpha0.1: [agent.table=td_sign, agent.alpha=0.1]
            td_sign_alpha0.3: [agent.table=td_sign, agent.alpha=0.3]
        ucb_q:
          # normalize=aspiration is not tried: for UCB-Q it acts exactly as global (a shift
          # within the state, to which UCB1-Tuned is invariant; tests/test_td_agents.py)
          base: [agent=ucb_q]
          grid: {agent.normalize: [global, per_state], agent.alpha: [0.05, 0.1, 0.3]}
    scales:
      smoke: {trials: 2, chunk: 2, trial: [task.episodes=3, task.episode_steps=200]}
      # quick: a look at the pipeline, not a result (its 5-min budget): 5 episodes
      quick: {trials: 2, chunk: 2, trial: [task.episodes=5]}
      # 30 episodes at paper scale (40 at 10 trials x 24 candidates: 480 s of a 48-min DAG)
      paper: {trials: 10, chunk: 10, trial: [task.episodes=30]}

  swing_robustness:
    description: >-
      Robustness of claims 2 and 3: every LS-Q reconstruction of docs/ls_q.md on every
      domain variant (the default, coarser and finer bar angle, no velocity sign, the
      rotation reward, the pre-recalibration domain, the hands' state with the posture),
      against the tuned Q-learning
      baselines; a specification is one (domain variant, reconstruction), its effect the
      reconstruction minus the better tuned Q-learning, paired by trial (lsq.analysis.robustness).
    analysis: swing_robustness
    seed: 20130204
    # one greedy evaluation episode at the end (claim 3's greedy_stagnant)
    trial: [task.greedy_evaluations=1]
    # a job per domain variant and stack (every scale stacks: at smoke and quick scale the
    # nine readings in one engine, the tuned baselines in another; at paper scale all
    # eleven in one): 4 jobs at paper scale
    problems:
      default: [task=giant_swing]
      bins6: [task=giant_swing, task.bar_angle_bins=6]  # coarser bar angle
      bins24: [task=giant_swing, task.bar_angle_bins=24]  # finer
      no_velocity_sign: [task=giant_swing, task.velocity_sign=false]  # the paper's incomplete state
      reward_rotation: [task=giant_swing, task.reward=rotation]
      hard: [task=giant_swing_hard]  # the domain before its recalibration (docs/giant_swing.md)
      # the state of the second pass: the hands' hinge angle and the posture (216 states)
      hands_state: [task=giant_swing, task.state_angle=hands, task.include_posture=true]
    conditions:
      # Every reconstruction in docs/ls_q.md's table, each alone on the default (global,
      # visits, values, argmax), plus the pairing that passed every sanity task at gamma 0.9
      # (aspiration+softmax); per_state+discounted is left out (it behaves as per_state in
      # every sanity task), and so is ls_q_tuned (it is one of these readings, chosen on
      # the tuning seed).  Their alpha is the default 0.1: the robustness is over
      # readings and domains, the tuning is swing_tuning's.
      ls_q_global: [agent=ls_q]
      ls_q_per_state: [agent=ls_q, agent.normalize=per_state]
      ls_q_discounted: [agent=ls_q, agent.count=discounted]
      ls_q_aspiration: [agent=ls_q, agent.normalize=aspiration]
      ls_q_aspiration_running: [agent=ls_q, agent.normalize=aspiration, agent.aspiration=running]
      ls_q_td_sign: [agent=ls_q, agent.table=td_sign]
      ls_q_advantage_sign: [agent=ls_q, agent.table=advantage_sign]
      ls_q_softmax: [agent=ls_q, agent.selection=softmax]
      ls_q_aspiration_softmax: [agent=ls_q, agent.normalize=aspiration, agent.selection=softmax]
      q_egreedy_tuned: {tuned: swing_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: swing_tuning, group: q_softmax}
    robustness:
      variants: &ls_q_readings [ls_q_global, ls_q_per_state, ls_q_discounted, ls_q_aspiration,
        ls_q_aspiration_running, ls_q_td_sign, ls_q_advantage_sign, ls_q_softmax,
        ls_q_aspiration_softmax]
      baselines: [q_egreedy_tuned, q_softmax_tuned]
      # every robustness experiment is sized at least by this, declared before any run:
      # power >= 0.8 to detect a standardised paired effect of 0.8 after Holm over its 9
      # readings, which takes 26 paired trials (python -m lsq.analysis.power --effect 0.8
      # --tests 9).  The standard tasks' studies also bound the chance of an inconclusive
      # specification (inconclusive: 0.1, 46 trials); at 46 trials this one would cost about
      # 680 s more of job CPU, so the giant swing's stays at 26 (docs/design.md)
      power: {effect: 0.8, power: 0.8}
    scales:
      smoke:
        stack: true
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=100]
        problems: [default, no_velocity_sign]
      quick:
        stack: true
        trials: 3
        chunk: 3
        trial: [task.episodes=4]
        problems: [default, no_velocity_sign]
      # 26 trials (the power calculation above) x 20 episodes (+1 greedy) on the four
      # variants of the tabular state: 36 specifications x 26 paired trials, as the
      # standard tasks' studies vary their state alone.  reward_rotation, hard and
      # hands_state run at no scale (add them here): a reward or a physics defines
      # another task, not another specification of the one the claims are judged on, and
      # hard is the domain the calibration rejected (docs/design.md, "Which variants
      # run").  A domain's 11 conditions in one engine (286 trials, after the tuning):
      # 46.2 us per trial-step against 60.7 in an engine each (docs/performance.md)
      paper:
        stack: all
        trials: 26
        chunk: 26
        trial: [task.episodes=20]
        problems: [default, bins6, bins24, no_velocity_sign]

  swing_sensitivity:
    description: >-
      Sensitivity to the learning rate alpha and the discount gamma, Q-learning against
      LS-Q, with fewer trials and episodes than the main experiment.
    analysis: swing_sensitivity
    seed: 20130202
    target: ls_q
    # the whole grid in one job; at paper scale both conditions in one engine too (180
    # trials: a giant-swing engine of 30 paid 51-60 us per trial-step, one of 100 or
    # more 46-49; docs/performance.md)
    batch: all
    # 40 episodes: the main experiment's curves are within about 10% of their plateau by
    # then, and the paper-scale DAG has to fit its budget on 2 cores (docs/performance.md)
    trial: [task=giant_swing, task.episodes=40]
    sweep:
      agent.alpha: [0.05, 0.1, 0.3]
      agent.gamma: [0.8, 0.9, 0.95]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=200]
        problems: [alpha0.1_gamma0.9, alpha0.3_gamma0.8]
      # the grid's diagonal at quick scale, in one job (the 5-min budget)
      quick:
        stack: true
        trials: 3
        chunk: 3
        trial: [task.episodes=8]
        problems: [alpha0.05_gamma0.8, alpha0.1_gamma0.9, alpha0.3_gamma0.95]
      # 30 episodes at paper scale (the paper DAG's budget; docs/performance.md)
      paper: {trials: 10, chunk: 10, trial: [task.episodes=30], stack: true}

  swing_bins:
    description: >-
      Sensitivity to the coarseness of the observed state: the number of bar-angle bins.
    analysis: swing_sensitivity
    seed: 20130203
    target: ls_q
    trial: [task=giant_swing, task.episodes=40]  # as swing_sensitivity
    # the three bin counts (three tasks: no stacking) in one process per condition: one
    # start-up, not three
    batch: all
    sweep:
      task.bar_angle_bins: [6, 12, 24]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=200]
        problems: [bar_angle_bins6, bar_angle_bins12]
      quick: {trials: 3, chunk: 3, trial: [task.episodes=5], stack: true}
      # 30 episodes at paper scale, as swing_sensitivity
      paper: {trials: 10, chunk: 10, trial: [task.episodes=30], stack: true}

  acrobot:
    description: >-
      A negative control: dm_control's own acrobot (the suite's model, physics and
      swingup reward) from hanging still, the paper's protocol.  There the suite's reward
      (a tolerance of the tip's distance to a target above the pivot) stays below 1e-11
      for any motion the arms can make from hanging, so it gives a tabular learner no
      signal: the report shows every agent's reward beside the random level, and no
      claim is judged on it (docs/acrobot.md).
    analysis: acrobot
    seed: 20130301
    # the learnability criterion of the standard tasks, which this control is expected to fail
    learnable: {agent: q_egreedy}
    trial: [task=acrobot, task.initial_state=hanging]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
    scales:
      smoke: {trials: 2, chunk: 2, trial: [task.episodes=3, task.episode_steps=200]}
      quick: {trials: 2, chunk: 2, trial: [task.episodes=3], stack: true}
      # 20 trials x 20 episodes: enough to show a reward that never leaves 1e-11; the
      # four in one engine (one job, not four)
      paper: {trials: 20, chunk: 20, trial: [task.episodes=20], stack: true}

  acrobot_v1:
    description: >-
      Sutton and Barto's acrobot as gymnasium ships it (Acrobot-v1): -1 per 0.2-s step
      until the tip rises one link length above the pivot, at most 500 steps, a random
      start near hanging in every episode; the main experiment's agents at their defaults
      and with this task's own equal tuning (acrobot_v1_tuning).  Nobody here wrote it,
      and tabular Q-learning is known to learn it (docs/acrobot_v1.md).
    analysis: episodic
    seed: 20130401
    target: [ls_q, ls_q_tuned]
    # the task's learnability criterion, declared before any agent was compared: this
    # condition's learning gain over the random first episode has a 95% CI above zero and
    # it reaches the goal in at least this fraction of the last 10 episodes (the report)
    learnable: {agent: q_egreedy_tuned, success_last_10: 0.8}
    # two greedy evaluation episodes, halfway and at the end (claim 3's second measure)
    trial: [task=acrobot_v1, task.greedy_evaluations=2]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
      q_egreedy_tuned: {tuned: acrobot_v1_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: acrobot_v1_tuning, group: q_softmax}
      ls_q_tuned: {tuned: acrobot_v1_tuning, group: ls_q}
      ucb_q_tuned: {tuned: acrobot_v1_tuning, group: ucb_q}
    scales:
      smoke: {trials: 4, chunk: 4, trial: [task.episodes=4, task.episode_steps=100]}
      # quick scale: a look at the whole pipeline within its 5-min budget, not a result
      quick: {trials: 4, chunk: 4, trial: [task.episodes=10], stack: true}
      # 26 trials by the power rule of the giant swing's main experiment (13 tests per
      # metric); at paper scale all eight in one engine, which waits for the tuning: on
      # this task a step is mostly per-step Python work, shared by every trial (an engine
      # of 104 trials paid 15-16 us per trial-step; docs/performance.md)
      paper: {trials: 26, chunk: 26, trial: [task.episodes=300], stack: all}

  acrobot_v1_sensitivity:
    description: >-
      Claim 4 on Acrobot-v1: sensitivity to the learning rate alpha and the discount gamma,
      Q-learning against LS-Q, on swing_sensitivity's grid, with fewer trials and episodes
      than the main experiment (the task's tuning length).
    analysis: task_sensitivity
    seed: 20130402
    target: ls_q
    # the whole grid in one engine per condition, not swing_sensitivity's three points
    # per job: on these light tasks a step is mostly per-step overhead, and 90 trials
    # stepped together cost 0.56 x (Acrobot-v1) and 0.71 x (the cartpole) the
    # trial-episode of 30 (docs/performance.md)
    batch: all
    trial: [task=acrobot_v1, task.episodes=150]
    # the giant swing's grid, so that the three tasks' sweeps are the same settings
    sweep:
      agent.alpha: [0.05, 0.1, 0.3]
      agent.gamma: [0.8, 0.9, 0.95]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=100]
        problems: [alpha0.1_gamma0.9, alpha0.3_gamma0.8]
      # the grid's diagonal in one job, as swing_sensitivity (quick: a look, not a result)
      quick:
        stack: true
        trials: 2
        chunk: 2
        trial: [task.episodes=4]
        problems: [alpha0.05_gamma0.8, alpha0.1_gamma0.9, alpha0.3_gamma0.95]
      paper: {trials: 10, chunk: 10, stack: true}

  acrobot_v1_bins:
    description: >-
      Claim 4 on Acrobot-v1: sensitivity to the coarseness of the observed state, all four
      state variables' bin counts set together.
    analysis: task_sensitivity
    seed: 20130403
    target: ls_q
    trial: [task=acrobot_v1, task.episodes=150]  # as acrobot_v1_sensitivity
    # one step coarser and one finer than Sutton's (1996) 6 intervals per variable, every
    # variable together (a sweep of each alone would be 81 problems): three grids of one
    # physics, in one engine at paper scale
    batch: all
    problems:
      bins5: [task.theta1_bins=5, task.theta2_bins=5, task.dtheta1_bins=5, task.dtheta2_bins=5]
      bins6: [task.theta1_bins=6, task.theta2_bins=6, task.dtheta1_bins=6, task.dtheta2_bins=6]
      bins7: [task.theta1_bins=7, task.theta2_bins=7, task.dtheta1_bins=7, task.dtheta2_bins=7]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=100]
        problems: [bins5, bins6]
      # the two ends, in one job and one engine (the quick run's budget)
      quick:
        stack: true
        trials: 2
        chunk: 2
        trial: [task.episodes=4]
        problems: [bins5, bins7]
      paper: {trials: 10, chunk: 10, stack: true}

  acrobot_v1_tuning:
    description: >-
      Equal tuning on Acrobot-v1: swing_tuning's candidates and rule, on tuning trials of
      this task (a seed no evaluation experiment uses).
    analysis: task_tuning
    seed: 20130490
    trial: [task=acrobot_v1]
    # every group's candidates in one engine (240 trials at paper scale): per-step
    # overhead, as acrobot_v1's stack
    tuning: {select: *tuning_rule, stack: all, groups: *tuning_groups}
    scales:
      smoke: {trials: 2, chunk: 2, trial: [task.episodes=3, task.episode_steps=100]}
      quick: {trials: 2, chunk: 2, trial: [task.episodes=8], stack: true}
      paper: {trials: 10, chunk: 10, trial: [task.episodes=150]}

  acrobot_v1_robustness:
    description: >-
      Robustness of claims 2 and 3 on Acrobot-v1: every LS-Q reading of docs/ls_q.md on the
      task as declared and on its tabular state one interval coarser and one finer, against
      the tuned Q-learning of acrobot_v1_tuning; as swing_robustness (lsq.analysis.robustness).
    analysis: acrobot_v1_robustness
    seed: 20130404
    trial: [task=acrobot_v1, task.greedy_evaluations=1]
    batch: all
    # Declared before any run, with their reasons: Sutton's (1996) 6 intervals per
    # variable are a choice of ours (docs/acrobot_v1.md); one interval fewer and one more
    # on every variable (625 and 2401 states, against 1296) ask whether the verdict rests
    # on that choice.
    problems:
      default: []
      bins5: [task.theta1_bins=5, task.theta2_bins=5, task.dtheta1_bins=5, task.dtheta2_bins=5]
      bins7: [task.theta1_bins=7, task.theta2_bins=7, task.dtheta1_bins=7, task.dtheta2_bins=7]
    # the readings of swing_robustness, each alone, and this task's tuned baselines
    conditions:
      ls_q_global: [agent=ls_q]
      ls_q_per_state: [agent=ls_q, agent.normalize=per_state]
      ls_q_discounted: [agent=ls_q, agent.count=discounted]
      ls_q_aspiration: [agent=ls_q, agent.normalize=aspiration]
      ls_q_aspiration_running: [agent=ls_q, agent.normalize=aspiration, agent.aspiration=running]
      ls_q_td_sign: [agent=ls_q, agent.table=td_sign]
      ls_q_advantage_sign: [agent=ls_q, agent.table=advantage_sign]
      ls_q_softmax: [agent=ls_q, agent.selection=softmax]
      ls_q_aspiration_softmax: [agent=ls_q, agent.normalize=aspiration, agent.selection=softmax]
      q_egreedy_tuned: {tuned: acrobot_v1_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: acrobot_v1_tuning, group: q_softmax}
    robustness:
      variants: *ls_q_readings
      baselines: [q_egreedy_tuned, q_softmax_tuned]
      # declared before its run: power >= 0.8 for a standardised paired effect of 0.8
      # after Holm over the 9 readings (26 trials), and at most a 0.1 chance that a
      # specification ends inconclusive whatever its true effect (46 trials: python -m
      # lsq.analysis.power --effect 0.8 --tests 9 --inconclusive 0.1; docs/design.md)
      power: &answering_power {effect: 0.8, power: 0.8, inconclusive: 0.1}
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=100]
        problems: [default, bins5]
        stack: true
      quick: {trials: 3, chunk: 3, trial: [task.episodes=4], problems: [default, bins5], stack: true}
      # 46 trials (the power calculation's answering size) x 150 episodes, its tuning's
      # length; the 11 conditions of all three state variants in one engine (1,518 trials,
      # each on its variant's grid: Acrobot-v1 declares its bins as state_fields; it waits
      # for the tuning): 4.45 us per trial-step against 7.41 in an engine per variant at
      # 20 episodes (docs/performance.md)
      paper: {trials: 46, chunk: 46, trial: [task.episodes=150], stack: all}

  cartpole:
    description: >-
      dm_control's cartpole swing-up (suite.cartpole swingup, model and dense reward as
      installed): 1000 steps of 0.01 s from the suite's hanging start; the main
      experiment's agents at their defaults and with this task's own equal tuning
      (cartpole_tuning) (docs/cartpole.md).
    analysis: cartpole
    seed: 20130501
    target: [ls_q, ls_q_tuned]
    learnable: {agent: q_egreedy_tuned}
    trial: [task=cartpole, task.greedy_evaluations=2]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
      q_egreedy_tuned: {tuned: cartpole_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: cartpole_tuning, group: q_softmax}
      ls_q_tuned: {tuned: cartpole_tuning, group: ls_q}
      ucb_q_tuned: {tuned: cartpole_tuning, group: ucb_q}
    scales:
      smoke: {trials: 4, chunk: 4, trial: [task.episodes=4, task.episode_steps=200]}
      quick: {trials: 4, chunk: 4, trial: [task.episodes=4], stack: true}
      # 26 trials by the power rule of the giant swing's main experiment; all eight in
      # one engine at paper scale, as Acrobot-v1 (the same tables in one job)
      paper: {trials: 26, chunk: 26, trial: [task.episodes=60], stack: all}

  cartpole_sensitivity:
    description: >-
      Claim 4 on the cartpole swing-up: sensitivity to the learning rate alpha and the
      discount gamma, Q-learning against LS-Q, on swing_sensitivity's grid, with fewer
      trials and episodes than the main experiment (the task's tuning length).
    analysis: task_sensitivity
    seed: 20130502
    target: ls_q
    batch: all  # the whole grid in one engine per condition, as acrobot_v1_sensitivity
    trial: [task=cartpole, task.episodes=40]
    sweep:  # the giant swing's grid
      agent.alpha: [0.05, 0.1, 0.3]
      agent.gamma: [0.8, 0.9, 0.95]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=200]
        problems: [alpha0.1_gamma0.9, alpha0.3_gamma0.8]
      quick:
        stack: true
        trials: 2
        chunk: 2
        trial: [task.episodes=2]
        problems: [alpha0.05_gamma0.8, alpha0.1_gamma0.9, alpha0.3_gamma0.95]
      paper: {trials: 10, chunk: 10, stack: true}

  cartpole_bins:
    description: >-
      Claim 4 on the cartpole swing-up: sensitivity to the coarseness of the observed
      state, the number of pole-angle bins.
    analysis: task_sensitivity
    seed: 20130503
    target: ls_q
    trial: [task=cartpole, task.episodes=40]  # as cartpole_sensitivity
    batch: all  # three tasks, one process per condition
    # the default 12 halved and doubled, as swing_bins' bar angle (the pole angle is the
    # cartpole's angle of the swing; the cart position's 5 bins are kept)
    sweep:
      task.angle_bins: [6, 12, 24]
    conditions:
      q_egreedy: [agent=q_egreedy]
      ls_q: [agent=ls_q]
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=200]
        problems: [angle_bins6, angle_bins12]
      quick:  # the two ends, as acrobot_v1_bins
        stack: true
        trials: 2
        chunk: 2
        trial: [task.episodes=2]
        problems: [angle_bins6, angle_bins24]
      paper: {trials: 10, chunk: 10, stack: true}

  cartpole_tuning:
    description: >-
      Equal tuning on the cartpole swing-up: swing_tuning's candidates and rule, on tuning
      trials of this task (a seed no evaluation experiment uses).
    analysis: task_tuning
    seed: 20130590
    trial: [task=cartpole]
    tuning: {select: *tuning_rule, stack: all, groups: *tuning_groups}  # as acrobot_v1_tuning
    scales:
      smoke: {trials: 2, chunk: 2, trial: [task.episodes=3, task.episode_steps=200]}
      quick: {trials: 2, chunk: 2, trial: [task.episodes=3], stack: true}
      paper: {trials: 10, chunk: 10, trial: [task.episodes=40]}

  cartpole_robustness:
    description: >-
      Robustness of claims 2 and 3 on the cartpole swing-up: every LS-Q reading of
      docs/ls_q.md on the task as declared, with the pole angle's bins halved and doubled,
      and without the velocity signs, against the tuned Q-learning of cartpole_tuning; as
      swing_robustness (lsq.analysis.robustness).
    analysis: cartpole_robustness
    seed: 20130504
    trial: [task=cartpole, task.greedy_evaluations=1]
    # Declared before any run, with their reasons: the 12 angle bins are ours
    # (docs/cartpole.md); halved and doubled as the giant swing's bar angle is; without the
    # velocity signs the state is the pole's and cart's position alone, the giant swing's
    # no_velocity_sign (the paper's incomplete state).
    problems:
      default: []
      angle_bins6: [task.angle_bins=6]
      angle_bins24: [task.angle_bins=24]
      no_velocity_sign: [task.velocity_sign=false]
    conditions:
      # the readings of swing_robustness, each alone, and this task's tuned baselines
      ls_q_global: [agent=ls_q]
      ls_q_per_state: [agent=ls_q, agent.normalize=per_state]
      ls_q_discounted: [agent=ls_q, agent.count=discounted]
      ls_q_aspiration: [agent=ls_q, agent.normalize=aspiration]
      ls_q_aspiration_running: [agent=ls_q, agent.normalize=aspiration, agent.aspiration=running]
      ls_q_td_sign: [agent=ls_q, agent.table=td_sign]
      ls_q_advantage_sign: [agent=ls_q, agent.table=advantage_sign]
      ls_q_softmax: [agent=ls_q, agent.selection=softmax]
      ls_q_aspiration_softmax: [agent=ls_q, agent.normalize=aspiration, agent.selection=softmax]
      q_egreedy_tuned: {tuned: cartpole_tuning, group: q_egreedy}
      q_softmax_tuned: {tuned: cartpole_tuning, group: q_softmax}
    robustness:
      variants: *ls_q_readings
      baselines: [q_egreedy_tuned, q_softmax_tuned]
      power: *answering_power
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial: [task.episodes=3, task.episode_steps=200]
        problems: [default, no_velocity_sign]
        stack: true
      quick:
        {trials: 3, chunk: 3, trial: [task.episodes=3], problems: [default, no_velocity_sign], stack: true}
      # 46 trials (the power calculation's answering size) x 40 episodes, its tuning's
      # length; the 11 conditions in one engine and one job per state variant (the
      # cartpole's engine is physics-bound: a larger stack costs the same per trial-step,
      # and four jobs share the two cores; docs/performance.md)
      paper: {trials: 46, chunk: 46, trial: [task.episodes=40], stack: all}

  gym_cartpole:
    description: >-
      Any gymnasium environment by config (task=gymnasium), worked on gymnasium's
      CartPole-v1 (Barto, Sutton and Anderson 1983's cart-pole: +1 per 0.02-s step until
      the pole falls past 12 degrees or the cart leaves the track, at most 500 steps, a
      random start near upright in every episode) on their 162 boxes; the main
      experiment's agents at their defaults; success is balancing to the step limit
      (docs/gymnasium.md).  No claim reads it.
    analysis: episodic
    seed: 20130601
    target: ls_q
    trial: [task=gym_cartpole, task.greedy_evaluations=2]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
    scales:
      smoke: {trials: 4, chunk: 4, trial: [task.episodes=4, task.episode_steps=100], stack: true}
      quick: {trials: 4, chunk: 4, trial: [task.episodes=10], stack: true}
      # not at paper scale: a worked example runs there only if the budget allows it, and
      # the paper scale's margin is not assured on every day (docs/performance.md); quick
      # scale shows it
      paper: null

  dm_pendulum:
    description: >-
      Any dm_control suite task by config (task=dm_suite), worked on the suite's pendulum
      swingup as installed (20-s episodes of 0.02-s steps from a random angle, a torque
      too weak to lift the pole directly, reward 1 within 8 degrees of upright and 0
      elsewhere) on a declared grid of its observations; the main experiment's agents at
      their defaults; success is the suite's reward of 1 (docs/dm_suite.md).  No claim
      reads it.
    analysis: dm_suite
    seed: 20130701
    target: ls_q
    trial: [task=dm_pendulum, task.greedy_evaluations=2]
    conditions:
      q_egreedy: [agent=q_egreedy]
      q_softmax: [agent=q_softmax]
      ls_q: [agent=ls_q]
      ucb_q: [agent=ucb_q]
    scales:
      smoke: {trials: 2, chunk: 2, trial: [task.episodes=3, task.episode_steps=100], stack: true}
      quick: {trials: 2, chunk: 2, trial: [task.episodes=3], stack: true}
      # not at paper scale: a worked example runs there only if the budget allows it, and
      # the paper scale's margin is not assured on every day (docs/performance.md) for
      # 20 trials x 50 episodes, stacked: 331-363 s of CPU, 1.2 GiB (docs/dm_suite.md)
      paper: null

# The paper's claims (docs/methods.md section 4) and the experiments that judge them: the
# report computes each verdict from these experiments' statistics.  A claim with
# `family: <claim>` is that claim on another task (the same judge; `task` names the task);
# the report's summary gives a family one line, its verdict per task and "holds on k of n
# tasks", and the forest plot groups its rows by family and task.
claims:
  ls_beats_ucb1_tuned:
    statement: LS outperforms UCB1-Tuned on two-armed bandits (Oyo and Takahashi 2013).
    judge: bandit_target_vs_baseline
    experiments: [bandit, bandit_grid, bandit_random]
    target: ls
    baseline: ucb1_tuned
    robustness: bandit_grid  # its specifications: the grid's two-armed problems
  ls_q_learns_faster:
    statement: LS-Q learns the giant swing faster than Q-learning (reward per 1000 steps over time).
    task: giant swing
    judge: learns_faster
    experiments: [swing]
    target: ls_q
    baselines: [q_egreedy, q_softmax]  # the paper's "Q-learning": both selection rules
    robustness: swing_robustness  # the line "holds in k of n specifications, fails in m"
  ls_q_avoids_stagnant_loops:
    statement: >-
      Q-learning's values fluctuate and its policy gets caught in stagnant loops; LS-Q
      avoids or escapes them (fraction of trials stuck, time to first giant swing).
    task: giant swing
    judge: avoids_stagnant_loops
    experiments: [swing]
    target: ls_q
    baselines: [q_egreedy, q_softmax]
    robustness: swing_robustness
  ls_q_needs_no_tuning:
    statement: LS-Q performs well without parameter tuning (sensitivity over alpha, gamma, bins).
    task: giant swing
    judge: needs_no_tuning
    experiments: [swing_sensitivity, swing_bins]
    target: ls_q
    baseline: q_egreedy
    # each agent's gain from equal tuning in the main experiment (tuned minus default
    # condition, learning reward): needing less tuning is a smaller gain (lsq.analysis.claims)
    tuning_gain:
      experiment: swing
      metric: learning_reward
      pairs: {ls_q: ls_q_tuned, q_egreedy: q_egreedy_tuned, q_softmax: q_softmax_tuned, ucb_q: ucb_q_tuned}
  # Claims 2 and 3 again, on each agent's configuration from equal tuning; numbered
  # after claim 4 so that claims 1-4 keep their numbers.
  ls_q_learns_faster_tuned:
    statement: >-
      LS-Q learns the giant swing faster than Q-learning, each with its configuration from
      equal tuning (swing_tuning).
    task: giant swing
    judge: learns_faster
    experiments: [swing]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    robustness: swing_robustness
  ls_q_avoids_stagnant_loops_tuned:
    statement: >-
      Q-learning gets caught in stagnant loops and LS-Q avoids or escapes them, each with its
      configuration from equal tuning (swing_tuning).
    task: giant swing
    judge: avoids_stagnant_loops
    experiments: [swing]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    robustness: swing_robustness
  # Claims 2, 3, 5 and 6 again on two standard tasks that nobody here wrote and where
  # tabular Q-learning is known to learn: the same judges; the first success (the goal
  # reached) times them instead of the first giant swing.  The summary says, per family,
  # on how many of the three tasks each holds.  dm_control's acrobot judges no claim: it is
  # the negative control (its experiment's description).
  ls_q_learns_faster_acrobot_v1:
    statement: LS-Q learns faster than Q-learning on gymnasium's Acrobot-v1 (steps to the goal per episode).
    family: ls_q_learns_faster
    task: Acrobot-v1
    judge: learns_faster
    experiments: [acrobot_v1]
    target: ls_q
    baselines: [q_egreedy, q_softmax]
    first: first_success_episode
    robustness: acrobot_v1_robustness
  ls_q_avoids_stagnant_loops_acrobot_v1:
    statement: >-
      Q-learning gets caught in stagnant loops and LS-Q avoids or escapes them, on
      gymnasium's Acrobot-v1 (fraction of trials stuck, time to first success).
    family: ls_q_avoids_stagnant_loops
    task: Acrobot-v1
    judge: avoids_stagnant_loops
    experiments: [acrobot_v1]
    target: ls_q
    baselines: [q_egreedy, q_softmax]
    first: first_success_episode
    robustness: acrobot_v1_robustness
  ls_q_learns_faster_tuned_acrobot_v1:
    statement: >-
      LS-Q learns faster than Q-learning on gymnasium's Acrobot-v1, each with its
      configuration from equal tuning on that task (acrobot_v1_tuning).
    family: ls_q_learns_faster_tuned
    task: Acrobot-v1
    judge: learns_faster
    experiments: [acrobot_v1]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    first: first_success_episode
    robustness: acrobot_v1_robustness
  ls_q_avoids_stagnant_loops_tuned_acrobot_v1:
    statement: >-
      Q-learning gets caught in stagnant loops and LS-Q avoids or escapes them, on
      gymnasium's Acrobot-v1, each with its configuration from equal tuning on that task.
    family: ls_q_avoids_stagnant_loops_tuned
    task: Acrobot-v1
    judge: avoids_stagnant_loops
    experiments: [acrobot_v1]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    first: first_success_episode
    robustness: acrobot_v1_robustness
  ls_q_learns_faster_cartpole:
    statement: LS-Q learns faster than Q-learning on dm_control's cartpole swing-up (dense reward per episode).
    family: ls_q_learns_faster
    task: cartpole swing-up
    judge: learns_faster
    experiments: [cartpole]
    target: ls_q
    baselines: [q_egreedy, q_softmax]
    first: first_success_episode
    robustness: cartpole_robustness
  ls_q_avoids_stagnant_loops_cartpole:
    statement: >-
      Q-learning gets caught in stagnant loops and LS-Q avoids or escapes them, on
      dm_control's cartpole swing-up (fraction of trials stuck, time to first success).
    family: ls_q_avoids_stagnant_loops
    task: cartpole swing-up
    judge: avoids_stagnant_loops
    experiments: [cartpole]
    target: ls_q
    baselines: [q_egreedy, q_softmax]
    first: first_success_episode
    robustness: cartpole_robustness
  ls_q_learns_faster_tuned_cartpole:
    statement: >-
      LS-Q learns faster than Q-learning on dm_control's cartpole swing-up, each with its
      configuration from equal tuning on that task (cartpole_tuning).
    family: ls_q_learns_faster_tuned
    task: cartpole swing-up
    judge: learns_faster
    experiments: [cartpole]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    first: first_success_episode
    robustness: cartpole_robustness
  ls_q_avoids_stagnant_loops_tuned_cartpole:
    statement: >-
      Q-learning gets caught in stagnant loops and LS-Q avoids or escapes them, on
      dm_control's cartpole swing-up, each with its configuration from equal tuning on that task.
    family: ls_q_avoids_stagnant_loops_tuned
    task: cartpole swing-up
    judge: avoids_stagnant_loops
    experiments: [cartpole]
    target: ls_q_tuned
    baselines: [q_egreedy_tuned, q_softmax_tuned]
    first: first_success_episode
    robustness: cartpole_robustness
  # Claim 4 again on the two standard tasks: the same judge on each task's own sweeps, and
  # the gain from that task's equal tuning in its main experiment.
  ls_q_needs_no_tuning_acrobot_v1:
    statement: >-
      LS-Q performs well without parameter tuning on gymnasium's Acrobot-v1 (sensitivity
      over alpha, gamma, bins).
    family: ls_q_needs_no_tuning
    task: Acrobot-v1
    judge: needs_no_tuning
    experiments: [acrobot_v1_sensitivity, acrobot_v1_bins]
    target: ls_q
    baseline: q_egreedy
    tuning_gain:
      experiment: acrobot_v1
      metric: learning_reward
      pairs: {ls_q: ls_q_tuned, q_egreedy: q_egreedy_tuned, q_softmax: q_softmax_tuned, ucb_q: ucb_q_tuned}
  ls_q_needs_no_tuning_cartpole:
    statement: >-
      LS-Q performs well without parameter tuning on dm_control's cartpole swing-up
      (sensitivity over alpha, gamma, bins).
    family: ls_q_needs_no_tuning
    task: cartpole swing-up
    judge: needs_no_tuning
    experiments: [cartpole_sensitivity, cartpole_bins]
    target: ls_q
    baseline: q_egreedy
    tuning_gain:
      experiment: cartpole
      metric: learning_reward
      pairs: {ls_q: ls_q_tuned, q_egreedy: q_egreedy_tuned, q_softmax: q_softmax_tuned, ucb_q: ucb_q_tuned}
