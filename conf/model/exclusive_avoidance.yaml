# The appendix's exclusive avoidance, made non-separable: at every conflict that is real under the
# accumulated delays, exactly the flight designated by a_k flies the dog-leg (offset model.offset_nm,
# legs at model.angle_deg, delay d_{i,k} at the flight's ground speed: speed=trajectories from the
# dataset, else model.speed_kt); nobody manoeuvres elsewhere; manoeuvre delays accumulate.
# See atmexp/models/exclusive_avoidance.py and atmexp/models/manoeuvre.py.
defaults:
  - /schema.model.exclusive_avoidance
name: exclusive_avoidance
