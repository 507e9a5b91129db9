# A generic CiA 402 servo drive, as the standard (CiA 402-2, CiA 301) describes it: nothing
# vendor specific. Start here for a drive the bench has no profile of, then check it against
# the drive's EDS: `rcm-hil drives check-profile configs/drives/profiles/cia402.yaml DRIVE.eds`.
name: generic CiA 402 servo drive
device_type: 0x00020192
pdo:
  rpdo1:
    - {index: 0x6040, bits: 16, signed: false}   # controlword
    - {index: 0x6071, bits: 16, signed: true}    # target torque, ‰ of 0x6076
  rpdo2:
    - {index: 0x607A, bits: 32, signed: true}    # target position
  tpdo1:
    - {index: 0x6064, bits: 32, signed: true}    # position actual value, increments
    - {index: 0x606C, bits: 32, signed: true}    # velocity actual value
  tpdo2:
    - {index: 0x6041, bits: 16, signed: false}   # statusword
    - {index: 0x6077, bits: 16, signed: true}    # torque actual value, ‰ of 0x6076
units: {counts_per_rev: 4096, velocity_unit_rpm: 1.0}   # set to the motor's encoder
rated_torque_mnm: 0                # the joint's transmission.rated_torque (checked at boot)
commissioning_torque_permille: 100 # 10 % of rated until the joint is marked commissioned
heartbeat: {producer_ms: 100, timeout_ms: 300, consumer_ms: 300}
abort_connection_option: 3         # quick stop (CiA 402 0x6007: 0 none, 1 fault, 2 disable
                                   # voltage, 3 quick stop)
quirks: {reset_communication_before_fault_reset: []}
homing: {method: 37, offset_counts: 0}   # 37: current position is home; absolute: an abs. encoder
brake: null                        # {release_delay_ms, engage_delay_ms} for a motor with a brake
