# Any day in the study's TrajDataV2 format (plain or .gz), e.g. the real NASA file if you have it:
#   atmexp dataset=trajdata dataset.path=/path/to/TrajDataV2_20120729.txt.gz
#   dataset.on_error: raise | skip (drop bad rows/flights, log and record the counts)
#   dataset.cluster_rule: study | strict
defaults:
  - /schema.dataset.trajdata
name: trajdata
