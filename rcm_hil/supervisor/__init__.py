"""`rcm-hil run`: starts, watches and stops the emulator and recorder around the controller."""
