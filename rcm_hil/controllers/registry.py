"""Controller types by their configuration name, and the factory the bench calls."""

from __future__ import annotations

from typing import Any

from rcm_hil.controllers.base import Controller
from rcm_hil.controllers.fsmcc import FsmccParams, FuzzySlidingModeController
from rcm_hil.controllers.pid import PidController, PidParams
from rcm_hil.controllers.smc import SlidingModeController, SmcParams
from rcm_hil.model.nominal import NominalModel

ControllerParams = PidParams | SmcParams | FsmccParams

CONTROLLER_TYPES: dict[str, type[ControllerParams]] = {
    PidParams.TYPE: PidParams,
    SmcParams.TYPE: SmcParams,
    FsmccParams.TYPE: FsmccParams,
}

_IMPLEMENTATIONS: dict[type[ControllerParams], Any] = {
    PidParams: PidController,
    SmcParams: SlidingModeController,
    FsmccParams: FuzzySlidingModeController,
}


def build_controller(params: ControllerParams, model: NominalModel) -> Controller[Any]:
    """The controller that `params` configures, using `model` as its nominal dynamics."""
    try:
        implementation = _IMPLEMENTATIONS[type(params)]
    except KeyError:
        raise TypeError(f"no controller for parameters of type {type(params).__name__}") from None
    return implementation(params, model)
