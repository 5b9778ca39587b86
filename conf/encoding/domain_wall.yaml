# Domain wall (Chancellor 2019; Chen, Stollenwerk and Chancellor 2021): N_d bits per flight, a single
# wall; value and band indicators are linear, so a conflict costs at most 4 couplers per value.
# Needs larger λ_encoding than one-hot (penalty=certified derives it). See atmexp/qubo/encodings/domain_wall.py.
defaults:
  - /schema.encoding.domain_wall
name: domain_wall
