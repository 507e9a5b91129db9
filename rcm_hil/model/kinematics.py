"""Joint types of the RCM chain (paper Table I).

Joint order 5, 6, 7 = index 0, 1, 2: two revolute joints then one prismatic joint. The
chain's geometry itself is folded into the closed-form dynamics of `rcm_hil.model.nominal`.
"""

REVOLUTE = (True, True, False)
"""Joint type per index: joints 5 and 6 revolute (rad), joint 7 prismatic (m)."""
