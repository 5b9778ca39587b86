# The smallest weights the encoding's sufficient bound proves valid: E* + margin·(one delay step's energy),
# where E* is λ_delay·f_delay at the exact delay optimum (penalty.encoding/conflict are ignored).
defaults:
  - /schema.penalty.certified
strategy: certified
