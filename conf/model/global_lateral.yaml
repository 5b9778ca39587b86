# The appendix's global modifications: a departure delay and a lateral sinusoidal shape θ (NM) per
# flight (θ sin(π u/L) off the cruise path; 0 = wind-optimal); conflicts of every shaped pair found
# by the same detection; cost Σ d_i + extra flight time. Needs instance=component (trajectories).
# See atmexp/models/global_lateral.py and docs/models.md.
defaults:
  - /schema.model.global_lateral
name: global_lateral
