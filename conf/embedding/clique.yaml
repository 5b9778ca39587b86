# busclique (minorminer): a clique embedding of every logical variable; needs a clique that fits.
# target, missing qubits, chain_strength, chain_break and cache: as for every strategy, see minorminer.yaml.
defaults:
  - /schema.embedding.clique
strategy: clique
