"""A campaign file (``configs/campaigns/*.yaml``), loaded strictly like every configuration,
and the runs it stands for: every controller under every condition, each with its own seed.

A condition changes the emulated plant only (the truth), never the controller's nominal model:
that is what a mismatch is.
"""

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

from bench_common.config_fields import field_doc
from plant_emulator.params import JointParams, LinkParams, PlantParams
from rcm_hil.config.bench import BenchConfig, include_relative, load_bench_config
from rcm_hil.config.convert import from_data
from rcm_hil.config.errors import ConfigError
from rcm_hil.config.yaml_file import read_yaml
from rcm_hil.controllers.registry import ControllerParams
from rcm_hil.trajectories.registry import TrajectoryParams

# The levels of the plant's friction models that scale with "friction × k" (each model has
# the ones it has): Coulomb, breakaway and viscous.
_FRICTION_LEVELS = ("coulomb", "static", "viscous")


@dataclass(frozen=True, slots=True)
class Condition:
    """One plant condition every controller is run under."""

    name: str = field(metadata=field_doc("the condition's name in the report (nominal, …)"))
    plant_inertia_scale: float = field(
        default=1.0,
        metadata=field_doc(
            "factor on every link mass and link inertia tensor of the emulated plant (its "
            "truth; the controller's nominal model keeps its own): 1.2 = the plant 20 % "
            "heavier than the controller believes. Motor rotor inertias are not scaled",
            0.01,
            100.0,
        ),
    )
    friction_scale: float = field(
        default=1.0,
        metadata=field_doc(
            "factor on the emulated plant's joint friction on every joint (Coulomb, "
            "breakaway and viscous levels), which the controllers are not told",
            0.0,
            100.0,
        ),
    )

    def plant(self, plant: PlantParams) -> PlantParams:
        """``plant`` under this condition."""
        k = self.plant_inertia_scale
        links: tuple[LinkParams, LinkParams, LinkParams] = tuple(  # type: ignore[assignment]
            dataclasses.replace(
                link, mass=k * link.mass, inertia=tuple(k * i for i in link.inertia)
            )
            for link in plant.links
        )
        joints: tuple[JointParams, JointParams, JointParams] = tuple(  # type: ignore[assignment]
            dataclasses.replace(joint, friction=self._friction(joint.friction))
            for joint in plant.joints
        )
        return dataclasses.replace(plant, links=links, joints=joints)

    def _friction(self, friction: object) -> object:
        names = {f.name for f in dataclasses.fields(friction)}  # type: ignore[arg-type]
        return dataclasses.replace(
            friction,
            **{  # type: ignore[type-var]
                level: self.friction_scale * getattr(friction, level)
                for level in _FRICTION_LEVELS
                if level in names
            },
        )


@dataclass(frozen=True, slots=True)
class CampaignSpec:
    """What a campaign runs: its controllers × its conditions, on one trajectory."""

    duration: float = field(metadata=field_doc("bench time of every run, s", 1e-3))
    trajectory: TrajectoryParams = field(metadata=field_doc("the reference motion of every run"))
    controllers: tuple[ControllerParams, ...] = field(
        metadata=field_doc(
            "the controllers compared, each a component {type, params} or {include: "
            "file}; one of each type"
        )
    )
    conditions: tuple[Condition, ...] = field(
        metadata=field_doc("the plant conditions every controller is run under")
    )
    bench: str = field(
        default="../bench.yaml",
        metadata=field_doc(
            "the bench configuration every run starts from, relative to this file; its "
            "clock is set to lockstep"
        ),
    )
    seed: int = field(
        default=0,
        metadata=field_doc(
            "seed of the first run; run i (controllers within conditions, in file order) "
            "gets seed + i, as its faults.seed",
            0,
        ),
    )

    def __post_init__(self) -> None:
        if not self.controllers:
            raise ValueError("controllers: at least one is needed")
        if not self.conditions:
            raise ValueError("conditions: at least one is needed")
        kinds = [c.TYPE for c in self.controllers]
        if len(set(kinds)) != len(kinds):
            raise ValueError(f"controllers: each type once (got {', '.join(kinds)})")
        names = [c.name for c in self.conditions]
        if len(set(names)) != len(names):
            raise ValueError(f"conditions: each name once (got {', '.join(names)})")


@dataclass(frozen=True, slots=True)
class RunPlan:
    """One run of a campaign: which controller under which condition, its seed and its full
    configuration, and the MCAP file name it records into."""

    index: int
    controller: str
    condition: str
    seed: int
    config: BenchConfig
    mcap_name: str


def load_campaign(path: Path) -> CampaignSpec:
    """The campaign in ``path`` (strict: an unknown key, controller or trajectory is a
    ConfigError naming the file and the key path)."""
    data = read_yaml(path)
    if not isinstance(data, dict):
        raise ConfigError(str(path), "", "expected a mapping at the top level")
    return from_data(CampaignSpec, data, str(path), include=include_relative)


def plan_runs(spec: CampaignSpec, path: Path, duration: float | None = None) -> tuple[RunPlan, ...]:
    """Every run of ``spec`` (read from ``path``, which its ``bench`` is relative to), in order:
    conditions in file order, each with every controller; ``duration`` (s) overrides the
    spec's."""
    bench = path.parent / spec.bench
    if not bench.is_file():
        raise ConfigError(str(path), "bench", f"no bench configuration {bench}")
    seconds = spec.duration if duration is None else duration
    base = load_bench_config(bench, ("clock.mode=lockstep", f"duration=!!float {seconds!r}"))
    runs = []
    for condition in spec.conditions:
        plant = condition.plant(base.emulator.plant)
        for controller in spec.controllers:
            index = len(runs)
            seed = spec.seed + index
            try:
                config = dataclasses.replace(
                    base,
                    controller=controller,
                    trajectory=spec.trajectory,
                    emulator=dataclasses.replace(base.emulator, plant=plant),
                    faults=dataclasses.replace(base.faults, seed=seed),
                )
            except ValueError as exc:
                raise ConfigError(str(path), f"conditions[{condition.name}]", str(exc)) from None
            slug = condition.name.replace(" ", "-").replace("/", "-")
            runs.append(
                RunPlan(
                    index,
                    controller.TYPE,
                    condition.name,
                    seed,
                    config,
                    f"{index:02d}_{slug}_{controller.TYPE}_seed{seed}.mcap",
                )
            )
    return tuple(runs)
