# Regenerate the synthetic day from dataset.generator; compares it with the shipped file.
#   atmexp task=generate_day task.output=/tmp/synthetic_nat_day.trajdata.gz
defaults:
  - /schema.task.generate_day
name: generate_day
output: ${project_root:}/outputs/generated/synthetic_nat_day.trajdata.gz
