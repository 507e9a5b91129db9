# The emulated RCM plant (truth side) of the paper: Zou et al., "An Adaptive Fuzzy Sliding Mode
# Control for Minimally Invasive Surgical Robot's Remote Center Mechanisms", Table I and §IV.A.
# Mirrors plant_emulator.params.default_plant_params() field by field (a test checks it).
# Units are SI; joint order 5, 6, 7. Joint 7 is prismatic: its "torques" are N, positions m.
#
# Frames are the standard-DH frames of docs/rcm_model.md. All joint axes meet at the origin of
# frame 1, (0, 0, d5) in the base: the remote centre. Frame 1: y1 points back along the joint-5
# axis (y1 = −z0), z1 is the joint-6 axis. Frame 2: z2 is the instrument (joint-7) axis.
# Values marked ASSUMED are not in the paper; they are physically plausible guesses for a
# ~1 m, ~6.6 kg RCM arm and can be replaced by identified values.

links:
  - # link 1, turned by joint 5
    mass: 3.0339            # kg, Table I
    com: [0.0, 0.4858, 0.08]  # m, ASSUMED: halfway along the joint-5 axis (d5 / 2 behind the
                              # remote centre), 80 mm beside it where the parallelogram sits
    inertia: [0.24, 0.01, 0.24]  # kg·m², ASSUMED: slender 0.97 m beam, m·L²/12 ≈ 0.24 across,
                                 # m·r²/2 with r ≈ 80 mm ≈ 0.01 about its long axis (y1)
  - # link 2, the parallelogram turned by joint 6
    mass: 2.9139            # kg, Table I
    com: [0.15, 0.0, -0.30]   # m, ASSUMED: the parallelogram bars sit 0.15 m beside the
                              # instrument axis and 0.30 m behind the remote centre along it
    inertia: [0.04, 0.04, 0.006]  # kg·m², ASSUMED: ~0.4 m structure, m·L²/12 ≈ 0.04 across,
                                  # small about the instrument axis (z2)
  - # link 3, the instrument carriage moved by joint 7
    mass: 0.6684            # kg, Table I
    com: [0.0, 0.0, -0.15]    # m, ASSUMED: on the instrument axis, 0.15 m behind the frame-3
                              # origin (carriage and motor pack at the proximal end)
    inertia: [0.009, 0.009, 0.0001]  # kg·m², ASSUMED: 0.4 m shaft, m·L²/12 ≈ 0.009 across,
                                     # m·r²/2 with r ≈ 15 mm about the shaft
d5: 0.9715                  # m, Table I (971.5 mm)
# The paper's "gravity vector" [−cos(π/6), 0, sin(π/6)]·9.8 m/s² in the base frame, as printed.
gravity: [-8.4870489570875, 0.0, 4.9]
joints:
  - # joint 5, rotary
    motor:
      torque_constant: 0.05       # N·m/A, ASSUMED: typical 24–48 V brushless servo motor
      rotor_inertia: 7.87e-6      # kg·m², Table I (J_m); reflected N²·J_m = 0.964 kg·m²
      viscous: 0.0                # N·m·s/rad, ASSUMED 0: the paper's measured F_v (15·q̇)
                                  # already lumps all viscous losses at the joint
      current_time_constant: 1.0e-4  # s, ASSUMED: ~1.6 kHz current-loop bandwidth
      peak_torque: 0.5            # N·m, ASSUMED: 2.5 × the 0.2 N·m rated torque (0x6076)
      brake_holding_torque: 0.4   # N·m, ASSUMED: a spring-applied holding brake of 2 × rated
                                  # torque on the motor shaft (140 N·m at the joint)
    reducer:
      ratio: 350.0                # η, Table I
      efficiency: 1.0             # ASSUMED 1: eq. (1) has no efficiency; losses are in F_v
      lead: 0.0                   # rotary
      stiffness: 0.0              # rigid, as in eq. (1)
      backlash: 0.0               # rad
    friction:
      type: coulomb_viscous       # paper §IV.A: F = 15·q̇ + 6·sgn(q̇)
      params:
        coulomb: 6.0              # N·m
        viscous: 15.0             # N·m·s/rad
    encoder:
      counts_per_rev: 4096        # counts per motor rev after quadrature (docs/rcm_model.md)
    q_min: -1.5707963267948966    # rad, ASSUMED end stop −π/2
    q_max: 1.5707963267948966     # rad, ASSUMED end stop +π/2
  - # joint 6, rotary (parallelogram)
    motor:
      torque_constant: 0.05       # N·m/A, ASSUMED as joint 5
      rotor_inertia: 3.33e-6      # kg·m², Table I; reflected N²·J_m = 0.456 kg·m²
      viscous: 0.0                # N·m·s/rad, ASSUMED 0 (see joint 5)
      current_time_constant: 1.0e-4  # s, ASSUMED as joint 5
      peak_torque: 0.5            # N·m, ASSUMED 2.5 × rated 0.2 N·m
      brake_holding_torque: 0.4   # N·m, ASSUMED as joint 5 (148 N·m at the joint)
    reducer:
      ratio: 370.0                # η, Table I
      efficiency: 1.0             # ASSUMED (see joint 5)
      lead: 0.0                   # rotary
      stiffness: 0.0              # rigid
      backlash: 0.0               # rad
    friction:
      type: coulomb_viscous       # paper §IV.A: F = 15·q̇ + 6·sgn(q̇)
      params:
        coulomb: 6.0              # N·m
        viscous: 15.0             # N·m·s/rad
    encoder:
      counts_per_rev: 4096
    q_min: -1.0471975511965976    # rad, ASSUMED end stop −π/3 (parallelogram range)
    q_max: 1.0471975511965976     # rad, ASSUMED end stop +π/3
  - # joint 7, prismatic (harmonic reducer + lead screw)
    motor:
      torque_constant: 0.025      # N·m/A, ASSUMED: smaller motor
      rotor_inertia: 1.38e-6      # kg·m², Table I; reflected N²·J_m = 94.9 kg (N = 8294 rad/m)
      viscous: 0.0                # N·m·s/rad, ASSUMED 0 (see joint 5)
      current_time_constant: 1.0e-4  # s, ASSUMED as joint 5
      peak_torque: 0.125          # N·m, ASSUMED 2.5 × rated 0.05 N·m
      brake_holding_torque: 0.1   # N·m, ASSUMED 2 × rated (829 N on the instrument)
    reducer:
      ratio: 132.0                # η, Table I
      efficiency: 1.0             # ASSUMED (see joint 5)
      lead: 0.1                   # m per reducer output revolution (docs/rcm_model.md default)
      stiffness: 0.0              # rigid
      backlash: 0.0               # m
    friction:
      type: coulomb_viscous       # ASSUMED small (docs/rcm_model.md): F = 2·q̇ + 0.5·sgn(q̇)
      params:
        coulomb: 0.5              # N
        viscous: 2.0              # N·s/m
    encoder:
      counts_per_rev: 4096
    q_min: 0.0                    # m, ASSUMED: instrument retracted
    q_max: 0.25                   # m, ASSUMED: 250 mm insertion stroke
substeps: 10                # per control period: 0.1 ms steps at 1 kHz; the current lag is solved
                            # exactly, the rigid plant's fastest mode is far slower than 10 kHz
velocity_filter_time_constant: 1.0e-3  # s, ASSUMED: the drive's velocity-actual low-pass
q0: [0.0, 0.0, 0.1]         # rad, rad, m: arm centred, instrument 100 mm in
