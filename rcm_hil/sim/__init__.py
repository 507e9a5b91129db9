"""In-process closed-loop simulation: the bench's physics and controllers without CAN."""
