"""Replaying a recording: its messages back onto Zenoh with their recorded timing, its master
frames back onto a CAN bus (`rcm-hil replay`)."""
