# scratch: the main experiment and the tuning at 1.5 N m (docs/giant_swing.md)
scale: paper
experiments:
  swing:
    description: 'The paper''s main experiment (its Fig. 4): each agent learns the
      giant swing from hanging still, 1000-step episodes, the first one uniformly
      random.'
    analysis: swing
    seed: 20130201
    target:
    - ls_q
    - ls_q_tuned
    calibration_agent: q_egreedy_tuned
    trial:
    - task=giant_swing
    - task.greedy_evaluations=2
    - task.servo_torque_limit=1.5
    conditions:
      q_egreedy:
      - agent=q_egreedy
      q_softmax:
      - agent=q_softmax
      ls_q:
      - agent=ls_q
      ucb_q:
      - agent=ucb_q
      q_egreedy_tuned:
        tuned: swing_tuning
        group: q_egreedy
      q_softmax_tuned:
        tuned: swing_tuning
        group: q_softmax
      ls_q_tuned:
        tuned: swing_tuning
        group: ls_q
      ucb_q_tuned:
        tuned: swing_tuning
        group: ucb_q
    scales:
      smoke:
        trials: 4
        chunk: 4
        trial:
        - task.episodes=4
        - task.episode_steps=200
      quick:
        trials: 8
        chunk: 8
        trial:
        - task.episodes=15
      paper:
        trials: 50
        chunk: 50
  swing_tuning:
    description: 'Equal tuning: every agent tries six configurations on tuning trials
      (a seed no evaluation experiment uses); the selection rule below is fixed before
      the run, and each agent''s choice runs in the main experiment beside its defaults.'
    analysis: swing_tuning
    seed: 20130290
    trial:
    - task=giant_swing
    - task.episodes=40
    - task.servo_torque_limit=1.5
    tuning:
      select:
        metric: learning_reward
      stack: true
      groups:
        q_egreedy:
          base:
          - agent=q_egreedy
          grid:
            agent.epsilon:
            - 0.05
            - 0.1
            - 0.2
            agent.alpha:
            - 0.1
            - 0.3
        q_softmax:
          base:
          - agent=q_softmax
          grid:
            agent.tau:
            - 0.03
            - 0.1
            - 0.3
            agent.alpha:
            - 0.1
            - 0.3
        ls_q:
          base:
          - agent=ls_q
          candidates:
            global_alpha0.1:
            - agent.alpha=0.1
            global_alpha0.3:
            - agent.alpha=0.3
            aspiration_alpha0.1:
            - agent.normalize=aspiration
            - agent.alpha=0.1
            aspiration_alpha0.3:
            - agent.normalize=aspiration
            - agent.alpha=0.3
            td_sign_alpha0.1:
            - agent.table=td_sign
            - agent.alpha=0.1
            td_sign_alpha0.3:
            - agent.table=td_sign
            - agent.alpha=0.3
        ucb_q:
          base:
          - agent=ucb_q
          grid:
            agent.normalize:
            - global
            - per_state
            agent.alpha:
            - 0.05
            - 0.1
            - 0.3
    scales:
      smoke:
        trials: 2
        chunk: 2
        trial:
        - task.episodes=3
        - task.episode_steps=200
      quick:
        trials: 3
        chunk: 3
        trial:
        - task.episodes=10
      paper:
        trials: 10
        chunk: 10
        trial:
        - task.episodes=30
claims:
  ls_q_learns_faster:
    statement: LS-Q learns the giant swing faster than Q-learning (reward per 1000
      steps over time).
    judge: learns_faster
    experiments:
    - swing
    target: ls_q
    baselines:
    - q_egreedy
    - q_softmax
  ls_q_avoids_stagnant_loops:
    statement: Q-learning's values fluctuate and its policy gets caught in stagnant
      loops; LS-Q avoids or escapes them (fraction of trials stuck, time to first
      giant swing).
    judge: avoids_stagnant_loops
    experiments:
    - swing
    target: ls_q
    baselines:
    - q_egreedy
    - q_softmax
  ls_q_learns_faster_tuned:
    statement: LS-Q learns the giant swing faster than Q-learning, each with its configuration
      from equal tuning (swing_tuning).
    judge: learns_faster
    experiments:
    - swing
    target: ls_q_tuned
    baselines:
    - q_egreedy_tuned
    - q_softmax_tuned
  ls_q_avoids_stagnant_loops_tuned:
    statement: Q-learning gets caught in stagnant loops and LS-Q avoids or escapes
      them, each with its configuration from equal tuning (swing_tuning).
    judge: avoids_stagnant_loops
    experiments:
    - swing
    target: ls_q_tuned
    baselines:
    - q_egreedy_tuned
    - q_softmax_tuned
