# Seeded percentile-bootstrap intervals over reads for p, R99 and T99 (*_ci_low, *_ci_high):
#   metrics.ci_level, metrics.bootstrap_resamples, metrics.seed
defaults:
  - /schema.metrics
