# The study's model: one departure delay per flight, min Σ d_i with d_i − d_j ∉ B_k. See atmexp/models/departure_delay.py.
defaults:
  - /schema.model.departure_delay
name: departure_delay
