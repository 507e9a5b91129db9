# Classical sliding-mode control with a boundary layer (paper §II, eqs. 6 and 9).
type: smc
params:
  lam: [10.0, 10.0, 10.0]          # λ, 1/s (Table II)
  a: [20.0, 20.0, 20.0]            # A, N·m·s/rad (N·s/m for joint 7) (Table II)
  k: [1.5, 1.5, 1.5]               # switching gain K, N·m (N): the paper leaves it open
  switching: sat                   # sat (eq. 9) | sgn (eq. 6)
  boundary_layer: [0.1, 0.1, 0.1]  # Δ of eq. 9, rad/s (m/s)
