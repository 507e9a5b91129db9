"""Controllers found through the entry-point group: the built-ins, a user's package, and the
entry points that cannot serve (a one-line error naming them)."""

import sys
import textwrap
from pathlib import Path

import pytest

from rcm_hil.config.bench import load_bench_config
from rcm_hil.config.errors import ConfigError
from rcm_hil.controllers import registry
from rcm_hil.model import ModelParams, NominalModel

CONFIG = Path(__file__).parents[3] / "configs" / "bench.yaml"

USER_MODULE = """
from dataclasses import dataclass, field
from typing import ClassVar

from rcm_hil.controllers.base import Internals


@dataclass(frozen=True, slots=True)
class PdParams:
    TYPE: ClassVar[str] = "{name}"
    kp: tuple[float, ...] = field(default=(400.0, 400.0, 40000.0),
                                  metadata={{"doc": "N·m/rad, N/m", "min": 0.0}})
    kd: tuple[float, ...] = field(default=(40.0, 40.0, 4000.0),
                                  metadata={{"doc": "N·m·s/rad, N·s/m", "min": 0.0}})


class PdController:
    Params = PdParams

    def __init__(self, params, model):
        self.params, self.model = params, model

    def initial_state(self):
        return None

    def update(self, t, state, ref, meas, dt):
        e = tuple(meas.q[i] - ref.q[i] for i in range(3))
        de = tuple(meas.dq[i] - ref.dq[i] for i in range(3))
        tau = tuple(-self.params.kp[i] * e[i] - self.params.kd[i] * de[i] for i in range(3))
        return tau, None, Internals(e=e, s=de)
"""


def write_package(site: Path, name: str, entry_points: str, module: str = USER_MODULE) -> None:
    """A distribution `NAME_ctl` installed in `site` (its dist-info as pip writes it)."""
    package = site / f"{name}_ctl"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text(module.format(name=name))
    dist_info = site / f"{name}_ctl-1.0.dist-info"
    dist_info.mkdir()
    (dist_info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {name}-ctl\nVersion: 1.0\n")
    (dist_info / "entry_points.txt").write_text(textwrap.dedent(entry_points))


@pytest.fixture
def site(tmp_path, monkeypatch):
    """A directory on sys.path, the controller types read afresh with it and after it."""
    monkeypatch.syspath_prepend(str(tmp_path))
    registry.controller_types.cache_clear()
    yield tmp_path
    for name in [m for m in sys.modules if m.endswith("_ctl")]:
        del sys.modules[name]
    registry.controller_types.cache_clear()


def test_the_built_ins_are_entry_points():
    types = registry.controller_types()
    assert set(types) == {"pid", "smc", "fsmcc"}
    assert "from rcm-hil" in types["pid"].entry_point


def test_a_user_controller_is_configured_and_built(site):
    write_package(site, "pd", "[rcm_hil.controllers]\npd = pd_ctl:PdController\n")
    assert set(registry.CONTROLLER_TYPES) == {"pid", "smc", "fsmcc", "pd"}
    config = load_bench_config(CONFIG, ("controller={type: pd, params: {kp: [1, 2, 3]}}",))
    assert type(config.controller).__name__ == "PdParams" and config.controller.kp == (1, 2, 3)
    controller = registry.build_controller(config.controller, NominalModel(ModelParams()))
    assert type(controller).__name__ == "PdController"


def test_an_unknown_controller_lists_the_installed_ones(site):
    write_package(site, "pd", "[rcm_hil.controllers]\npd = pd_ctl:PdController\n")
    with pytest.raises(
        ConfigError,
        match=r"controller\.type: 'nope' is not one of fsmcc, pd, "
        r"pid, smc",
    ):
        load_bench_config(CONFIG, ("controller={type: nope}",))


@pytest.mark.parametrize(
    ("entry_points", "module", "reason"),
    [
        (
            "[rcm_hil.controllers]\nbad = bad_ctl.missing:Nope\n",
            USER_MODULE,
            r"entry point rcm_hil\.controllers: bad = bad_ctl\.missing:Nope \(from bad-ctl 1\.0\): "
            r"cannot be loaded: ModuleNotFoundError",
        ),
        (
            "[rcm_hil.controllers]\nbad = bad_ctl:PdController\n",
            "raise RuntimeError('boom')\n",
            r"bad = bad_ctl:PdController \(from bad-ctl 1\.0\): "
            r"cannot be loaded: RuntimeError: boom",
        ),
        (
            "[rcm_hil.controllers]\nbad = bad_ctl:PdParams\n",
            USER_MODULE,
            r"bad = bad_ctl:PdParams .*is not a controller class with a `Params` dataclass",
        ),
        (
            "[rcm_hil.controllers]\nother = bad_ctl:PdController\n",
            USER_MODULE,
            r"other = bad_ctl:PdController .*Params\.TYPE is 'bad', not the entry point's name "
            r"'other'",
        ),
        (
            "[rcm_hil.controllers]\npid = bad_ctl:PdController\n",
            USER_MODULE,
            # which of the two is found first depends on sys.path: both are named
            r"^(?=.*pid = bad_ctl:PdController)(?=.*pid = rcm_hil\.controllers\.pid:PidController)"
            r".*conflicts with .*rename one of them",
        ),
    ],
)
def test_an_entry_point_that_cannot_serve_is_named(site, entry_points, module, reason):
    write_package(site, "bad", entry_points, module)
    with pytest.raises(ConfigError, match=reason):
        load_bench_config(CONFIG)
