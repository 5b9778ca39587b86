# The embedded default: a synthetic North Atlantic day (984 flights), calibrated to the study's
# published statistics. NOT the study's real NASA file, which is not public (see README, "Data").
# Regenerate it bit for bit: atmexp task=generate_day task.output=/tmp/day.trajdata.gz
#   dataset.on_error: raise | skip;  dataset.cluster_rule: study | strict
defaults:
  - /schema.dataset.synthetic_nat
name: synthetic_nat
path: ${project_root:}/data/synthetic_nat_day.trajdata.gz
