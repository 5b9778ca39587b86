# The experiments' launcher (conf/experiment/*.yaml select it): Hydra's joblib launcher, two jobs
# at a time on the local machine. One place to change how parallel every experiment runs.
#   atmexp -m experiment=fig13_t99 hydra.launcher.n_jobs=4      # for one sweep
defaults:
  - joblib
n_jobs: 2
