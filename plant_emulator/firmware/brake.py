"""The drive's control of its motor's spring-applied holding brake (EPOS4-like).

The drive switches one output, "set brake" (0x60FE:01 bit 0, CiA 402), and knows the brake only
by its delays: closed `engage_delay_ms` after the output was set, open `release_delay_ms` after it
was cleared. At power-on the output is set and the brake closed (no current, the spring holds).
The drive reports the brake as closed (statusword bit 14, manufacturer specific) while it counts
it closed: from the end of the engage delay to the end of the release delay.
"""

from drivers.cia402.drive_options import BrakeParams


class HoldingBrake:
    """One drive's brake output and what it knows of the brake; times in s (monotonic)."""

    def __init__(self, params: BrakeParams | None) -> None:
        self.present = params is not None
        self._engage_s = params.engage_delay_ms / 1000.0 if params is not None else 0.0
        self._release_s = params.release_delay_ms / 1000.0 if params is not None else 0.0
        self.output = True
        """"Set brake" output: True = commanded closed."""
        self._since = float("-inf")  # when the output last changed, s

    def reset(self) -> None:
        """Power-on: output set, the brake closed."""
        self.output = True
        self._since = float("-inf")

    def engage(self, now: float) -> None:
        """Set the output at `now` (s) unless it is set."""
        if not self.output:
            self.output, self._since = True, now

    def release(self, now: float) -> None:
        """Clear the output at `now` (s) unless it is clear."""
        if self.output:
            self.output, self._since = False, now

    def closed(self, now: float) -> bool:
        """Whether the brake holds the motor at `now` (s), as far as the drive knows; never
        without a brake."""
        if not self.present:
            return False
        if self.output:
            return now - self._since >= self._engage_s
        return now - self._since < self._release_s

    def closes_at(self, now: float) -> float:
        """When the brake will be (or was) closed, s; `now` when there is no brake or the
        output is clear (nothing to wait for)."""
        if not self.present or not self.output:
            return now
        return max(now, self._since + self._engage_s)

    def engaging(self, now: float) -> bool:
        """Output set, brake not yet closed at `now` (s): the drive keeps its torque."""
        return self.present and self.output and now - self._since < self._engage_s

    def releasing(self, now: float) -> bool:
        """Output clear, brake not yet open at `now` (s): the drive applies no torque yet."""
        return self.present and not self.output and now - self._since < self._release_s
