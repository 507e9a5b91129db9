# maxon EPOS4 positioning controller in cyclic synchronous torque (reference/cia402.md "maxon
# EPOS4 defaults"). Its default PDOs carry no torque: the bench remaps RxPDO1/2 and TxPDO1/2 and
# reads the mapping back. Values marked [verify] in the reference: check them against your
# drive's EDS (`rcm-hil drives check-profile … epos4.eds`) and firmware manual.
name: maxon EPOS4
device_type: 0x00020192
pdo:
  rpdo1:
    - {index: 0x6040, bits: 16, signed: false}   # controlword
    - {index: 0x6071, bits: 16, signed: true}    # target torque, ‰ of 0x6076
  rpdo2:
    - {index: 0x607A, bits: 32, signed: true}    # target position (following-error check)
  tpdo1:
    - {index: 0x6064, bits: 32, signed: true}    # position actual value, inc
    - {index: 0x606C, bits: 32, signed: true}    # velocity actual value, rpm (0x60A9 default)
  tpdo2:
    - {index: 0x6041, bits: 16, signed: false}   # statusword
    - {index: 0x6077, bits: 16, signed: true}    # torque actual value, ‰ of 0x6076
units: {counts_per_rev: 4096, velocity_unit_rpm: 1.0}   # e.g. a 1024-line encoder × 4
rated_torque_mnm: 0                # set per joint from the motor's data (EPOS Studio writes it)
commissioning_torque_permille: 100
heartbeat: {producer_ms: 100, timeout_ms: 300, consumer_ms: 300}
abort_connection_option: 3         # EPOS4 default: quick stop [verify: sources swap 2 and 3]
quirks:
  # After a CAN passive (0x8120) or heartbeat (0x8130) fault the EPOS4 wants NMT reset
  # communication before it takes the fault reset [verify].
  reset_communication_before_fault_reset: [0x8120, 0x8130]
homing: {method: 37, offset_counts: 0}   # 37: current position; an absolute encoder: absolute
brake: null                        # the brake's data sheet: {release_delay_ms, engage_delay_ms}
