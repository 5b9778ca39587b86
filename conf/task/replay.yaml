# Re-analyse the samples an earlier run saved, offline:  atmexp task=replay task.run_id=<run id>
# The instance, QUBO and embedding are the original run's; the chain-break method (embedding.chain_break)
# and the metrics settings are this run's (raw embedded samples are re-unembedded).
# task.tracking_uri: the store holding that run (null: tracking.uri).
defaults:
  - /schema.task.replay
name: replay
