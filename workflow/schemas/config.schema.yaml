$schema: "https://json-schema.org/draft/2020-12/schema"
title: lsq pipeline config (config/config.yaml)
description: Experiments as data; every parameter value lives in the Hydra tree (config/hydra).
type: object
required: [scale, experiments]
additionalProperties: false
$defs:
  name:
    type: string
    pattern: "^[A-Za-z0-9][A-Za-z0-9_.+-]*$"
    not: {pattern: "\\.\\."}
  override:
    type: string
    description: A Hydra override, e.g. agent.epsilon=0.2
    pattern: "^[A-Za-z_+~][A-Za-z0-9_.@/+~-]*=[^\\s;&|`$<>\\\\'\"]*$"
  overrides:
    type: array
    items: {$ref: "#/$defs/override"}
  named_overrides:
    type: object
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties: {$ref: "#/$defs/overrides"}
  tuned_condition:
    type: object
    description: run the configuration that tuning experiment `tuned` selected for `group`
    required: [tuned, group]
    additionalProperties: false
    properties:
      tuned: {$ref: "#/$defs/name"}
      group: {$ref: "#/$defs/name"}
  tuning:
    type: object
    description: equal tuning; every group's candidates become conditions <group>.<candidate>
    required: [select, groups]
    additionalProperties: false
    properties:
      select:
        type: object
        required: [metric]
        additionalProperties: false
        properties:
          metric: {type: string, description: a per-trial summary of the analysis (lsq.analysis.stats)}
      groups:
        type: object
        minProperties: 1
        propertyNames: {$ref: "#/$defs/name"}
        additionalProperties:
          type: object
          additionalProperties: false
          properties:
            base: {$ref: "#/$defs/overrides"}
            grid:
              type: object
              minProperties: 1
              additionalProperties: {type: array, minItems: 1}
            candidates: {$ref: "#/$defs/named_overrides"}
      stack:
        anyOf: [{type: boolean}, {const: all}]
        description: >-
          run each group's candidates in one job (directory stack-NNN), or with "all"
          every group's in one: the engine steps them together (lsq.td.learn.run_chunks)
  scale_size:
    description: >-
      the experiment's size at this scale, or null: it does not run at this scale (no
      claim or tuned condition may read it there)
    anyOf: [{$ref: "#/$defs/size"}, {type: "null"}]
  size:
    type: object
    required: [trials]
    additionalProperties: false
    properties:
      trials: {type: integer, minimum: 1, description: trials per (problem, condition)}
      chunk: {type: integer, minimum: 1, description: trials simulated together in one job}
      trial: {$ref: "#/$defs/overrides"}
      problems:
        type: array
        minItems: 1
        items: {$ref: "#/$defs/name"}
        description: run only these problems at this scale (default all)
      stack:
        anyOf: [{type: boolean}, {const: all}]
        description: >-
          run the conditions together at this scale: one job for the untuned ones, one per
          tuning experiment for the tuned ones (directories stack-NNN), or with "all" every
          condition in one job (it waits for the tuning); the same numbers, fewer
          start-ups and a per-step overhead shared by more trials
properties:
  scale:
    enum: [smoke, quick, paper]
  experiments:
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/name"}
    additionalProperties:
      type: object
      required: [analysis, scales]
      anyOf: [{required: [conditions]}, {required: [tuning]}]
      additionalProperties: false
      properties:
        description: {type: string}
        analysis:
          type: string
          description: >-
            how its results are analysed: an analysis of lsq.registry (each task's, and the
            shared episodic, task_tuning, task_sensitivity), checked by lsq.run.plan
        seed: {type: integer, minimum: 0}
        target:
          description: the condition (or conditions) compared against every other one
          oneOf:
            - {$ref: "#/$defs/name"}
            - {type: array, minItems: 1, items: {$ref: "#/$defs/name"}}
        robustness:
          type: object
          description: >-
            specifications = variants x problems, each variant against the best of the
            baselines (lsq.analysis.robustness)
          required: [variants, baselines]
          additionalProperties: false
          properties:
            variants: {type: array, items: {$ref: "#/$defs/name"}}
            baselines: {type: array, items: {$ref: "#/$defs/name"}}
            power:
              type: object
              description: >-
                what each specification's test is sized for (lsq.analysis.power): a standardised
                paired effect, the power to detect it after Holm, and optionally the largest
                chance, whatever the true effect, that a specification ends inconclusive
                (neither detected nor excluded by the equivalence test)
              additionalProperties: false
              properties:
                effect: {type: number, exclusiveMinimum: 0}
                power: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
                inconclusive: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}
        calibration_agent:
          $ref: "#/$defs/name"
          description: >-
            the condition (tuned or not) of epsilon-greedy Q-learning whose own trials the
            domain calibration's criterion 5 judges (without it criterion 5 is not judged)
        learnable:
          type: object
          description: >-
            the task's learnability criterion (the report): the condition `agent`'s
            learning gain over the random first episode has a 95% CI above zero, and, if
            given, its success rate over the last 10 episodes is at least success_last_10
          required: [agent]
          additionalProperties: false
          properties:
            agent: {$ref: "#/$defs/name"}
            success_last_10: {type: number, minimum: 0, maximum: 1}
        trial: {$ref: "#/$defs/overrides"}
        problems: {$ref: "#/$defs/named_overrides"}
        sweep:
          type: object
          minProperties: 1
          additionalProperties: {type: array, minItems: 1}
        batch:
          description: problems simulated together in one job (a whole number, or all)
          oneOf: [{type: integer, minimum: 1}, {const: all}]
        conditions:
          type: object
          minProperties: 1
          propertyNames: {$ref: "#/$defs/name"}
          additionalProperties:
            oneOf: [{$ref: "#/$defs/overrides"}, {$ref: "#/$defs/tuned_condition"}]
        tuning: {$ref: "#/$defs/tuning"}
        scales:
          type: object
          required: [smoke, quick, paper]
          additionalProperties: false
          properties:
            smoke: {$ref: "#/$defs/scale_size"}
            quick: {$ref: "#/$defs/scale_size"}
            paper: {$ref: "#/$defs/scale_size"}
  claims:
    type: object
    additionalProperties:
      type: object
      required: [statement, judge, experiments]
      additionalProperties: false
      properties:
        statement: {type: string}
        judge: {type: string}
        experiments: {type: array, items: {$ref: "#/$defs/name"}}
        target: {$ref: "#/$defs/name"}
        baseline: {$ref: "#/$defs/name"}
        baselines: {type: array, minItems: 1, items: {$ref: "#/$defs/name"}}
        robustness:
          $ref: "#/$defs/name"
          description: the experiment whose specifications give the claim's robustness line
        problem:
          $ref: "#/$defs/name"
          description: the one problem of its experiments that the claim is judged on (default all)
        first:
          type: string
          description: the summary timing the first success (claims 2, 3; default first_swing_episode)
        family:
          $ref: "#/$defs/name"
          description: >-
            the claim this one is on another task (its family's head: a claim without
            'family', with the same judge); without it, the claim heads its own family
        task:
          type: string
          minLength: 1
          description: the task the claim is judged on, as the report names it (e.g. giant swing)
        tuning_gain:
          type: object
          description: each agent's gain from tuning (claim 4), tuned minus default condition
          required: [experiment, pairs]
          additionalProperties: false
          properties:
            experiment: {$ref: "#/$defs/name"}
            metric: {type: string}
            pairs:
              type: object
              minProperties: 1
              propertyNames: {$ref: "#/$defs/name"}
              additionalProperties: {$ref: "#/$defs/name"}
