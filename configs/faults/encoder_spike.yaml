# One glitch of joint 5's encoder 0.3 s into the run: position actual off by 100,000 counts
# (0.44 rad, a jump no joint can make in 1 ms) for one sample. Expected: the controller's
# tracking-error check (safety.tracking_error_max, 0.2 rad) stops every joint in that cycle,
# naming joint 5.
inject: ["encoder_spike:node=5,at=0.3,counts=100000"]
seed: 0
