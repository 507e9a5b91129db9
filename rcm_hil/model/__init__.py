"""The controller's nominal RCM model (the estimate; the truth lives in plant_emulator)."""

from rcm_hil.model.nominal import NominalModel
from rcm_hil.model.params import LinkInertia, ModelParams

__all__ = ["LinkInertia", "ModelParams", "NominalModel"]
