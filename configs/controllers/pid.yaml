# PID baseline with anti-windup and a filtered derivative, its gains placed on the nominal model
# (rcm_hil.controllers.pid.PidParams says the same; tests/rcm_hil/controllers/test_pid_tuning.py
# recomputes every number here from rcm_hil.model and Table II).
#   plant per joint: M̂ᵢᵢ q̈ = τ, M̂ᵢᵢ the nominal inertia at the start pose q = (0, 0, 0.1 m),
#     reflected motor inertia N²J_m included: 1.0652 kg·m², 0.83436 kg·m², 95.595 kg
#   closed loop M̂ᵢᵢ s³ + K_d s² + K_p s + K_i with all three poles at −p:
#     K_p = 3 M̂ᵢᵢ p², K_i = M̂ᵢᵢ p³, K_d = 3 M̂ᵢᵢ p
#   p: the bandwidth of Table II's sliding surface (e = s/(s + λ), −3 dB at λ = 10 rad/s) for
#     the triple pole 1/(1 + s/p)³: p = λ / √(2^(1/3) − 1) = 19.615 rad/s
#   derivative low-pass a decade above p: T_f = 1 / (10 p)
type: pid
params:
  kp: [1229.4, 963.02, 110340.0]   # N·m/rad (5, 6), N/m (7)
  ki: [8038.0, 6296.4, 721390.0]   # N·m/(rad·s), N/(m·s)
  kd: [62.678, 49.097, 5625.2]     # N·m·s/rad, N·s/m
  derivative_filter: 0.0050982     # T_f, s
  gravity_compensation: false      # a plain PID: the integrator takes up gravity
