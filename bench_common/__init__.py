"""What every package of the bench shares and none owns: the bottom layer.

drivers, plant_emulator and rcm_hil all import from here; this package imports none of them
(an import-linter contract in pyproject.toml), so a fact the three share has its one home here
instead of a copy in each.
"""
