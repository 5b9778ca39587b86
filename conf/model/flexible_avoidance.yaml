# The appendix's flexible avoidance: departure delays plus, at each conflict, an optional dog-leg
# manoeuvre (offset model.offset_nm, legs at model.angle_deg, delay d_{i,k} at the flight's ground
# speed: speed=trajectories from the dataset, else model.speed_kt) whose delays accumulate along the
# flight; a real conflict needs exactly one manoeuvring flight (at least one with both_may_move).
# See atmexp/models/flexible_avoidance.py and atmexp/models/manoeuvre.py.
defaults:
  - /schema.model.flexible_avoidance
name: flexible_avoidance
