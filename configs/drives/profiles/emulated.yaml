# The bench's emulated CiA 402 drive (plant_emulator.firmware: EPOS4-like defaults, CST only).
# drivers.master.profile.DriveProfile; `rcm-hil drives check-profile` checks it against the EDS
# that `rcm-hil emulate --export-eds DIR` writes.
name: RCM-HIL emulated CiA 402 drive
device_type: 0x00020192            # CiA 402 servo drive
pdo:                               # the bench's mapping (DESIGN §3), written and read back
  rpdo1:
    - {index: 0x6040, bits: 16, signed: false}   # controlword
    - {index: 0x6071, bits: 16, signed: true}    # target torque, ‰ of 0x6076
  rpdo2:
    - {index: 0x607A, bits: 32, signed: true}    # position demand (following-error check)
  tpdo1:
    - {index: 0x6064, bits: 32, signed: true}    # position actual, increments
    - {index: 0x606C, bits: 32, signed: true}    # velocity actual, rpm
  tpdo2:
    - {index: 0x6041, bits: 16, signed: false}   # statusword
    - {index: 0x6077, bits: 16, signed: true}    # torque actual, ‰ of 0x6076
units: {counts_per_rev: 4096, velocity_unit_rpm: 1.0}
rated_torque_mnm: 0                # per joint: the emulator's 0x6076 is the transmission's
commissioning_torque_permille: 100 # on hardware (a `virtual` stand-in) until commissioned
heartbeat: {producer_ms: 100, timeout_ms: 300, consumer_ms: 300}
abort_connection_option: 3         # quick stop on a lost master heartbeat
quirks: {reset_communication_before_fault_reset: []}
homing: {method: absolute, offset_counts: 0}        # as configs/drives/emulated.yaml's drives
brake: {release_delay_ms: 0, engage_delay_ms: 20}
