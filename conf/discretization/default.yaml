# Delay grid d_i ∈ {0, Δ_d, 2Δ_d, …, d_max}: delay_step = Δ_d, max_delay = d_max (minutes).
defaults:
  - /schema.discretization
# d_max follows instance.max_delay for component instances (the study's I_18 uses d_max = 18)
max_delay: ${oc.select:instance.max_delay,18}
