"""What every test process needs."""

import signal

# A test run started in the background of a non-interactive shell (`make test &`, nohup, some
# CI runners) inherits SIGINT ignored, and an ignored signal stays ignored across exec: every
# tool a test starts would then shrug off the Ctrl-C (SIGINT) the test stops it with, as
# python-can's logger does here. A handled signal is reset to its default at exec.
signal.signal(signal.SIGINT, signal.default_int_handler)
