# The emulated CiA 402 drives of joints 5, 6, 7 (plant_emulator.firmware.params.DriveParams).
# Rated torque 0x6076 per docs/rcm_model.md; everything else keeps the EPOS4-like defaults.
- node: 5
  rated_torque_mnm: 200
  name: "RCM-HIL emulated CiA 402 drive, joint 5"
  identity: {serial: 5}
- node: 6
  rated_torque_mnm: 200
  name: "RCM-HIL emulated CiA 402 drive, joint 6"
  identity: {serial: 6}
- node: 7
  rated_torque_mnm: 50
  name: "RCM-HIL emulated CiA 402 drive, joint 7"
  identity: {serial: 7}
