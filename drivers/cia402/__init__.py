"""CiA 402 drive profile: power states, controlword and statusword, object indices."""
