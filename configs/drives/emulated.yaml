# The emulated CiA 402 drives of joints 5, 6, 7 (plant_emulator.firmware.params.DriveParams).
# Rated torque 0x6076 per docs/rcm_model.md; everything else keeps the EPOS4-like defaults.
# brake: the motor's holding brake as the drive handles it (its holding torque is the plant's,
# configs/plant/rcm_paper.yaml); a release delay of 0 leaves the enable sequence as short as it
# was. homing: an absolute encoder with no offset, so what the drives report is the plant's
# encoder count (`method: 37` makes one incremental, referenced by homing mode).
- node: 5
  rated_torque_mnm: 200
  name: "RCM-HIL emulated CiA 402 drive, joint 5"
  identity: {serial: 5}
  brake: {release_delay_ms: 0, engage_delay_ms: 20}
  homing: {method: absolute, offset_counts: 0}
- node: 6
  rated_torque_mnm: 200
  name: "RCM-HIL emulated CiA 402 drive, joint 6"
  identity: {serial: 6}
  brake: {release_delay_ms: 0, engage_delay_ms: 20}
  homing: {method: absolute, offset_counts: 0}
- node: 7
  rated_torque_mnm: 50
  name: "RCM-HIL emulated CiA 402 drive, joint 7"
  identity: {serial: 7}
  brake: {release_delay_ms: 0, engage_delay_ms: 20}
  homing: {method: absolute, offset_counts: 0}
