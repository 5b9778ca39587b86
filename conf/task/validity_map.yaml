# Validity of the penalty weights (λ_encoding, λ_conflict) over penalty.map_lambdas (the study's Fig. 11),
# in the configured encoding.
#   atmexp task=validity_map instance.index=3 task.delay_steps=[3,6,9] [encoding=domain_wall]
#   (task.delay_steps empty: discretization.delay_step)
defaults:
  - /schema.task.validity_map
name: validity_map
