"""Sans-IO CANopen (CiA 301) codecs: pure functions between values and (COB-ID, bytes) frames."""
