"""The loop that owns timing: clock and pacer, safety, cycle statistics, the control loop."""
