# The study's penalty weights: λ_encoding = λ_conflict = λ_delay = 1 (penalty.encoding, .conflict, .delay).
# delay_scale: normalized (f_delay divided by d_max, as the study's code) | minutes.
defaults:
  - /schema.penalty.unit
strategy: unit
