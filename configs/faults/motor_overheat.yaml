# docs/faults.md: "EMCY from a drive (… over-temperature 0x4210)" from the drive's own I²t model —
# joint 6 runs into an obstacle at 0.05 s and its motor pushes against it. The bench's clamp
# (safety.tau_max) and the drive's following-error window would stop that long before the motor
# overheats; the campaign test widens both, and shortens the motor's thermal time constant to
# 1 s (--set safety.tau_max=[200,200,300] --set safety.tracking_error_max=[2,2,0.1]
# --set joints.1.following_error=1.5 --set emulator.drives.1.thermal_time_constant_s=1).
# Expected: drive 6 at its max torque (2 × rated) passes its I²t limit after τ · ln(4/3) and
# faults with EMCY 0x4210; a protective stop of every joint follows.
inject: ["locked:node=6,at=0.05"]
seed: 0
