# The smallest valid weights of the instance's validity map (task=validity_map computes the same map),
# over penalty.map_lambdas on both axes; exact switches + margin when the valid region is a box.
defaults:
  - /schema.penalty.from_map
strategy: from_map
