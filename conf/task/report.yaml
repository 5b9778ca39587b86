# One self-contained HTML page (images inline) from the latest parent run of every experiment.
#   atmexp task=report   →  outputs/report.html (and the run's report.html artifact)
defaults:
  - /schema.task.report
name: report
experiments: []          # empty: every conf/experiment/*.yaml
output: ${project_root:}/outputs/report.html
