"""Master side of the CAN wire: sans-IO CANopen codecs, CiA 402 profile, transport, master."""
