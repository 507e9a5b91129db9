"""Controller types by their configuration name, found through entry points, and the factory
the bench calls.

Every controller, the built-in ones included (pyproject.toml), is an entry point of the group
`rcm_hil.controllers`: `NAME = "package.module:ControllerClass"`. The class takes
`(params, model)`, implements `rcm_hil.controllers.base.Controller` and names its parameters
dataclass as `Params`, a frozen dataclass whose `TYPE` is NAME (the configuration's
`controller: {type: NAME, params: {...}}`). So a controller in another installed package appears
in `--controller`, in the configuration and wherever controllers are listed, with no edit here.
The entry points are read once, when the controller types are first asked for; a broken or
conflicting one is a `ControllerEntryPointError` naming it.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass
from importlib.metadata import EntryPoint, entry_points
from typing import Annotated, Any

from rcm_hil.config.convert import Members
from rcm_hil.config.errors import ConfigError
from rcm_hil.controllers.base import Controller
from rcm_hil.controllers.fsmcc import FsmccParams
from rcm_hil.controllers.pid import PidParams
from rcm_hil.controllers.smc import SmcParams
from rcm_hil.model.nominal import NominalModel

ENTRY_POINT_GROUP = "rcm_hil.controllers"


class ControllerEntryPointError(ConfigError):
    """An entry point of `ENTRY_POINT_GROUP` that cannot serve as a controller (bad input)."""

    def __init__(self, entry_point: EntryPoint, reason: str) -> None:
        super().__init__(f"entry point {_describe(entry_point)}", "", reason)


def _describe(entry_point: EntryPoint) -> str:
    dist = entry_point.dist
    where = f" (from {dist.name} {dist.version})" if dist is not None else ""
    return f"{ENTRY_POINT_GROUP}: {entry_point.name} = {entry_point.value}{where}"


@dataclass(frozen=True, slots=True)
class ControllerType:
    """One controller: its configuration name, parameters dataclass and implementation."""

    name: str
    params: type
    implementation: type
    entry_point: str


def _check(entry_point: EntryPoint) -> ControllerType:
    try:
        implementation = entry_point.load()
    except Exception as exc:  # whatever the user's module raises on import: say it, once
        raise ControllerEntryPointError(
            entry_point, f"cannot be loaded: {type(exc).__name__}: {exc}"
        ) from None
    params = getattr(implementation, "Params", None)
    if not isinstance(implementation, type) or not (
        isinstance(params, type) and dataclasses.is_dataclass(params)
    ):
        raise ControllerEntryPointError(
            entry_point, "is not a controller class with a `Params` dataclass"
        )
    if getattr(params, "TYPE", None) != entry_point.name:
        raise ControllerEntryPointError(
            entry_point,
            f"its Params.TYPE is {getattr(params, 'TYPE', None)!r}, not the "
            f"entry point's name {entry_point.name!r}",
        )
    missing = [
        m for m in ("initial_state", "update") if not callable(getattr(implementation, m, None))
    ]
    if missing:
        raise ControllerEntryPointError(entry_point, f"the class has no {', '.join(missing)}")
    return ControllerType(entry_point.name, params, implementation, _describe(entry_point))


@functools.cache
def controller_types() -> dict[str, ControllerType]:
    """Every installed controller by name, sorted.

    :raises ControllerEntryPointError: an entry point that does not load or does not fit, or
        two entry points of one name (which one runs would depend on sys.path).
    """
    found: dict[str, EntryPoint] = {}
    for entry_point in entry_points(group=ENTRY_POINT_GROUP):
        if (other := found.get(entry_point.name)) is not None and other.value != entry_point.value:
            raise ControllerEntryPointError(
                entry_point, f"conflicts with {_describe(other)}: rename one of them"
            )
        found[entry_point.name] = entry_point
    if not found:
        raise ConfigError(
            f"entry points {ENTRY_POINT_GROUP}",
            "",
            "no controller is installed (pip install -e . declares the built-ins)",
        )
    return {name: _check(found[name]) for name in sorted(found)}


def controller_params_types() -> tuple[type, ...]:
    """The parameters dataclasses of every installed controller (the configuration's union)."""
    return tuple(t.params for t in controller_types().values())


ControllerParams = Annotated[PidParams | SmcParams | FsmccParams, Members(controller_params_types)]
"""The configuration's controller field: statically the built-ins; when a configuration is
read, the parameters of every installed controller (the entry points')."""


def __getattr__(name: str) -> Any:
    # CONTROLLER_TYPES reads the entry points on first use, not when this module is imported
    if name == "CONTROLLER_TYPES":
        return {t.name: t.params for t in controller_types().values()}
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def build_controller(params: Any, model: NominalModel) -> Controller[Any]:
    """The controller that `params` configures, using `model` as its nominal dynamics."""
    for controller_type in controller_types().values():
        if type(params) is controller_type.params:
            return controller_type.implementation(params, model)
    raise TypeError(f"no controller for parameters of type {type(params).__name__}")
