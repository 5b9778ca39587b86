# The appendix's interstitial delays: a departure delay and an accumulated delay D_{i,k} at each
# conflict, delays added between conflicts in [0, model.max_interstitial] (null: d_max); only
# accumulated delays resolve conflicts; cost Σ_i D_{i,last}. See atmexp/models/interstitial_delay.py and docs/models.md.
defaults:
  - /schema.model.interstitial_delay
name: interstitial_delay
