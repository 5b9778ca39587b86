# A saved embedding: embedding.path=./embedding.json (atmexp's embedding.json, or {label: [qubits]}).
# target, missing qubits, chain_strength, chain_break and cache: as for every strategy, see minorminer.yaml.
defaults:
  - /schema.embedding.fixed
strategy: fixed
