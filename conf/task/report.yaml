# One self-contained HTML page (images inline) from the latest parent run of every experiment.
#   atmexp task=report   →  outputs/report.html (and the run's report.html artifact)
#   task.experiments: the experiments to show (empty: every conf/experiment/*.yaml)
defaults:
  - /schema.task.report
name: report
output: ${project_root:}/outputs/report.html
