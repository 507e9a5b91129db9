# rcm-hil default bench: virtual bus, three emulated drives (nodes 5, 6, 7), the paper's Table I
# plant, Table II gains, a trajectory within the paper's envelope (< 3 Hz, < π/3 rad/s,
# < 30 mm/s). Every key is checked strictly: see docs/conventions.md. Units SI.
duration: 10.0                     # s

bus:
  interface: rcm_virtual           # the bench's virtual CAN bus; socketcan (+ channel can0) for
  channel: bench                   # real drives, then set emulate: false
  bitrate: 1000000                 # bit/s
  emulate: true

clock:
  mode: realtime                   # realtime | lockstep
  period: 0.001                    # s: SYNC and control period (1 kHz)
  realtime_deadline: 0.8           # TPDOs due within this fraction of the period
  lockstep_timeout: 5.0            # s of wall time: a hang check (cycles end on the emulator's marker)

controller: {include: controllers/fsmcc.yaml}
trajectory: {include: trajectories/sinusoid.yaml}

model:                             # the controller's nominal model (rcm_hil.model.ModelParams)
  mass_scale: 1.0                  # 0.8 = the model thinks the links are 20 % lighter

# drive.profile: the drive model (configs/drives/profiles/: emulated, cia402, maxon_epos4).
# tpdo2_inhibit_100us: 0 reports a statusword change in the burst of the SYNC that caused it, so
# the enable sequence takes the same number of cycles every time (lockstep runs are
# deterministic); the change-driven TPDO2 costs the bus nothing in steady state anyway.
joints:
  - name: joint 5
    drive: {node: 5, max_torque_permille: 2000, tpdo2_inhibit_100us: 0,
            profile: {include: drives/profiles/emulated.yaml}}
    transmission: {counts_per_rev: 4096, ratio: 350.0, lead: 0.0, rated_torque: 0.2}
    following_error: 0.15             # rad: the drive's window (0x6065), inside safety's 0.2
  - name: joint 6
    drive: {node: 6, max_torque_permille: 2000, tpdo2_inhibit_100us: 0,
            profile: {include: drives/profiles/emulated.yaml}}
    transmission: {counts_per_rev: 4096, ratio: 370.0, lead: 0.0, rated_torque: 0.2}
    following_error: 0.15             # rad
  - name: joint 7
    drive: {node: 7, max_torque_permille: 2000, tpdo2_inhibit_100us: 0,
            profile: {include: drives/profiles/emulated.yaml}}
    transmission: {counts_per_rev: 4096, ratio: 132.0, lead: 0.1, rated_torque: 0.05}
    following_error: 0.015            # m

safety: {}                          # rcm_hil.loop.safety.SafetyLimits defaults

# Before tracking starts, a quintic moves the joints from where they are to the trajectory's
# first point, ending at its initial velocity (a ramp-in), within these limits per joint 5, 6, 7
# (until the drive profiles carry them); skipped within `tolerance` of it.
approach:
  max_speed: [0.8, 0.8, 0.03]        # rad/s, rad/s, m/s: at least the trajectory's initial speed
  max_acceleration: [5.0, 5.0, 0.5]  # rad/s², rad/s², m/s²
  tolerance: [0.001, 0.001, 0.0001]  # rad, rad, m
  gain_ramp: 0.05                    # s: the controller's output blended in from 0 to 1

emulator:
  plant: {include: plant/rcm_paper.yaml}
  drives: {include: drives/emulated.yaml}

recording:
  out_dir: logs
  flush_interval: 0.25             # s

faults:                            # injected into the virtual bus (rcm-hil run --inject adds)
  inject: []                       # e.g. ["drop:probability=0.02,from=drives"]
  seed: 0
