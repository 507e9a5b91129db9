"""How the bench is paced: the clock modes the configuration, the CLI and the emulator share."""

from typing import Literal, get_args

ClockMode = Literal["realtime", "lockstep"]
"""realtime: SYNC paced on the monotonic clock; lockstep: the emulator closes each cycle."""

CLOCK_MODES: tuple[ClockMode, ...] = get_args(ClockMode)
"""The modes, in the order messages and ``--clock`` choices list them."""
