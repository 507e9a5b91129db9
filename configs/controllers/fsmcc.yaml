# Adaptive fuzzy sliding-mode control with friction compensation (paper §III, eq. 12), Table II.
type: fsmcc
params:
  lam: [10.0, 10.0, 10.0]          # λ, 1/s
  a: [20.0, 20.0, 20.0]            # Λ (A), N·m·s/rad (N·s/m for joint 7)
  w: [1.5, 1.5, 1.5]               # W, N·m (N)
  gamma: 0.0001                    # Γ_i
  robust: sgn                      # sgn (paper) | sat
