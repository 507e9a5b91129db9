# One sinusoid per joint, inside the paper's envelope: peak speeds 2π·0.25·0.3 = 0.47 rad/s
# (< π/3) and 2π·0.25·0.015 = 24 mm/s (< 30 mm/s).
type: sinusoid
params:
  amplitude: [0.3, 0.3, 0.015]     # rad, rad, m
  frequency_hz: [0.25, 0.25, 0.25]
  phase: [0.0, 0.0, 0.0]           # rad
  offset: [0.0, 0.0, 0.1]          # rad, rad, m (joint 7 starts 100 mm in, as the plant)
