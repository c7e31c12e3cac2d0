# agent/ls.yaml: the LS agent (docs/methods.md section 2)
defaults:
  - base_ls
  - _self_
reference: pool  # pool: c, d pooled over the other arms; best_other: the other arm with the highest mean
aspiration: none  # none: the published LS on (S_i, F_i); mean: neutral point 1/2 at the mean reward so far (our reconstruction, docs/ls_q.md)
