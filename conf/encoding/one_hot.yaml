# One-hot (the study's): N_d + 1 bits per flight, exactly one set; one coupler per forbidden value pair.
# See atmexp/qubo/encodings/one_hot.py.
defaults:
  - /schema.encoding.one_hot
name: one_hot
