"""Component types by name, with typed and validated parameters, for custom drivelines.

A custom driveline (``drivetrain.models.custom``) names each component by its
type, as a TOML file does with ``type = "clutch"``. Every type has one parameter
dataclass (the fields a file may give) and a few typed options that choose a
variant (``rigid = true``, ``gear = 2``). Values a component leaves out may come
from a vehicle parameter set where the type has a section in it (an ``engine``
takes ``[engine]``); the others must be given.
"""

from __future__ import annotations

import dataclasses
import difflib
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from drivetrain.components.body import VehicleBody
from drivetrain.components.clutch import Clutch
from drivetrain.components.dual_mass import DualMassFlywheel, DualMassFlywheelParameters
from drivetrain.components.engine import Engine
from drivetrain.components.final_drive import FinalDrive
from drivetrain.components.gearbox import Gearbox
from drivetrain.components.multispeed import (
    ConstantMeshGearbox,
    ConstantMeshGearboxParameters,
    Lumping,
    ThreeShaftGearbox,
    ThreeShaftGearboxParameters,
)
from drivetrain.components.planetary import Member, PlanetaryGearSet, PlanetaryParameters
from drivetrain.components.shaft import Shaft
from drivetrain.components.wheel import Wheel
from drivetrain.errors import ParameterError
from drivetrain.parameters import (
    ClutchParameters,
    EngineParameters,
    FinalDriveParameters,
    GearboxParameters,
    VehicleBodyParameters,
    VehicleParameters,
    WheelParameters,
)
from drivetrain.parameters._fields import Bound, ComponentParameters, spec

__all__ = [
    "COMPONENT_TYPES",
    "ComponentType",
    "Option",
    "ShaftParameters",
    "component_type",
    "component_type_names",
]


@dataclass(frozen=True, kw_only=True)
class ShaftParameters(ComponentParameters):
    """Propeller shaft or driveshaft (Section 6.3.4, Fig 6.10).

    Unlike the vehicle set's ``[driveshaft]``, the lumped inertia and friction may
    be zero (left out), and a missing stiffness makes the shaft rigid.
    """

    section = "shaft"

    stiffness: float | None = spec(
        unit="N m/rad",
        symbol="k_S",
        optional=True,
        meaning="torsional stiffness; needed unless the option rigid is true",
    )
    damping: float = spec(
        unit="N m s/rad",
        symbol="R_Sv",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="internal (material) damping in parallel with the spring",
    )
    output_inertia: float = spec(
        unit="kg m^2",
        symbol="I_s",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="inertia lumped at the output end; 0 = none",
    )
    output_damping: float = spec(
        unit="N m s/rad",
        symbol="R_s",
        bound=Bound.NON_NEGATIVE,
        default=0.0,
        meaning="bearing friction at the output end; 0 = none",
    )


@dataclass(frozen=True)
class Option:
    """A typed option that chooses a variant of a component.

    Attributes
    ----------
    name : str
        Key in a component table.
    kind : type
        ``bool``, ``int`` or ``str``.
    default : Any
        Value when the key is left out (``None``: the component's own default).
    meaning : str
        What it does.
    choices : tuple of str, optional
        Allowed values of a ``str`` option.
    """

    name: str
    kind: type
    default: Any
    meaning: str
    choices: tuple[str, ...] | None = None

    def requirement(self) -> str:
        """The allowed values in words."""
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        return {bool: "true or false", int: "an integer >= 1", str: "a string"}[self.kind]

    def coerce(self, section: str, value: Any) -> Any:
        """Check ``value``; raise ParameterError naming ``section.name`` otherwise."""
        dotted = f"{section}.{self.name}"
        ok_type = isinstance(value, self.kind) and not (
            self.kind is int and isinstance(value, bool)
        )
        if not ok_type:
            err = ParameterError(
                f"{dotted} = {value!r} has the wrong type ({type(value).__name__}): "
                f"expected {self.requirement()}"
            )
        elif self.kind is int and value < 1:
            err = ParameterError(f"{dotted} = {value!r} is not allowed: expected an integer >= 1")
        elif self.choices and value not in self.choices:
            err = ParameterError(
                f"{dotted} = {value!r} is not allowed: expected {self.requirement()}"
            )
        else:
            return value
        err.parameter = dotted  # type: ignore[attr-defined]
        raise err


Factory = Callable[[ComponentParameters, dict[str, Any], str], Any]
Defaults = Callable[[VehicleParameters, dict[str, Any]], ComponentParameters | None]


@dataclass(frozen=True)
class ComponentType:
    """A component type that a custom driveline may name.

    Attributes
    ----------
    name : str
        Type name (``"clutch"``).
    description : str
        One line, with the chapter's section or figure.
    parameters : type
        The parameter dataclass; its fields are the keys of a component table.
    factory : callable
        ``(parameters, options, instance name) -> component`` (an object with
        ``build() -> Built``).
    options : tuple of Option
        Variant choices, also keys of a component table.
    defaults : callable, optional
        ``(vehicle, options) -> parameters`` from a vehicle set, for values left out.
    """

    name: str
    description: str
    parameters: type[ComponentParameters]
    factory: Factory
    options: tuple[Option, ...] = ()
    defaults: Defaults | None = None

    def keys(self) -> tuple[str, ...]:
        """Every key a component table of this type may have (besides ``type``, ``name``)."""
        fields = tuple(self.parameters.field_info())
        return fields + tuple(o.name for o in self.options)

    def make(
        self,
        values: Mapping[str, Any],
        *,
        vehicle: VehicleParameters | None = None,
        instance: str | None = None,
    ) -> Any:
        """Validate ``values`` and return the component.

        Parameters
        ----------
        values : mapping
            Parameter fields and options by key.
        vehicle : VehicleParameters, optional
            Source of the fields left out, where this type has a section in it.
        instance : str, optional
            The component's name in its driveline (default: the type name).

        Raises
        ------
        ParameterError
            For an unknown or missing key or a value that is not allowed; the
            message names the key, and ``.parameter`` is ``"<type>.<key>"``.
        """
        info = self.parameters.field_info()
        opts = {o.name: o for o in self.options}
        for key in values:
            if key not in info and key not in opts:
                allowed = self.keys()
                close = difflib.get_close_matches(str(key), allowed, n=2)
                hint = f"; did you mean {', '.join(close)}?" if close else ""
                raise _error(
                    f"{self.name}.{key}",
                    f"unknown key {key!r} for type {self.name!r}{hint} "
                    f"(allowed: {', '.join(allowed)})",
                )
        options = {o.name: o.default for o in self.options}
        for key, opt in opts.items():
            if key in values:
                options[key] = opt.coerce(self.name, values[key])
        given = {k: v for k, v in values.items() if k in info}
        base = self.defaults(vehicle, options) if (vehicle is not None and self.defaults) else None
        if base is None:
            for key in self.parameters.required_fields():
                if key not in given:
                    field = info[key]
                    source = (
                        ""
                        if self.defaults is None
                        else " (or a vehicle parameter set to take it from)"
                    )
                    raise _error(
                        f"{self.name}.{key}",
                        f"missing key {key!r} for type {self.name!r}: {field.meaning} "
                        f"[{field.unit}], {field.requirement()}{source}",
                    )
            params = self.parameters(**given)
        else:
            params = dataclasses.replace(base, **given)
        return self.factory(params, options, instance or self.name)


def _error(dotted: str, message: str) -> ParameterError:
    err = ParameterError(message)
    err.parameter = dotted  # type: ignore[attr-defined]
    return err


def _section(name: str) -> Defaults:
    return lambda vehicle, options: getattr(vehicle, name)


def _shaft_defaults(vehicle: VehicleParameters, options: dict[str, Any]):
    # only a driveshaft has values in a vehicle set; a propeller shaft must be given
    if options["role"] != "drive":
        return None
    d = vehicle.driveshaft
    return ShaftParameters(
        stiffness=d.stiffness,
        damping=d.damping,
        output_inertia=d.output_inertia,
        output_damping=d.output_damping,
    )


# chapter symbols of a driveshaft (Fig 6.10); a propeller shaft gets its own
_SHAFT_SYMBOLS = {
    "drive": ("k_S", "R_Sv", "I_s", "R_s"),
    "propeller": ("k_P", "R_Pv", "I_P", "R_P"),
}


def _make_shaft(params: ShaftParameters, options: dict[str, Any], instance: str) -> Shaft:
    role = options["role"]
    if params.stiffness is None and not options["rigid"]:
        # a forgotten stiffness must not quietly make the shaft rigid
        raise _error(
            "shaft.stiffness",
            f"missing key 'stiffness' for shaft {instance!r}: torsional stiffness [N m/rad], "
            "a number > 0 (or rigid = true)",
        )
    return Shaft(
        stiffness=None if options["rigid"] else params.stiffness,
        damping=params.damping,
        output_inertia=params.output_inertia,
        output_damping=params.output_damping,
        name=instance,
        symbols=_SHAFT_SYMBOLS[role],
        dotted=instance,
    )


_GEAR = Option("gear", int, 1, "the engaged gear, 1 = first")

COMPONENT_TYPES: dict[str, ComponentType] = {
    t.name: t
    for t in (
        ComponentType(
            "engine",
            "torque source T_e with flywheel inertia and friction (section 6.3.1, Fig 6.4)",
            EngineParameters,
            lambda p, o, n: Engine(p, crank_compliance=o["crank_compliance"]),
            (
                Option(
                    "crank_compliance", bool, True, "crankshaft spring when a stiffness is given"
                ),
            ),
            _section("engine"),
        ),
        ComponentType(
            "dual_mass_flywheel",
            "primary and secondary masses with an arc spring and damper",
            DualMassFlywheelParameters,
            lambda p, o, n: DualMassFlywheel(p),
        ),
        ComponentType(
            "clutch",
            "engaged clutch: springs, damping and output inertia (section 6.3.2, Fig 6.7)",
            ClutchParameters,
            lambda p, o, n: Clutch(p, rigid=o["rigid"]),
            (Option("rigid", bool, False, "leave out the spring"),),
            _section("clutch"),
        ),
        ComponentType(
            "gearbox",
            "selected ratio as an MTF with output inertia (section 6.3.3, Fig 6.9b)",
            GearboxParameters,
            lambda p, o, n: Gearbox(p, gear=o["gear"]),
            (_GEAR,),
            _section("gearbox"),
        ),
        ComponentType(
            "three_shaft_gearbox",
            "input shaft, layshaft and output shaft (Eqs 6.1, 6.2, Figs 6.8, 6.9)",
            ThreeShaftGearboxParameters,
            lambda p, o, n: ThreeShaftGearbox(p, lumping=o["lumping"]),
            (
                Option(
                    "lumping",
                    str,
                    Lumping.NONE.value,
                    "where the shaft inertias are placed",
                    tuple(x.value for x in Lumping),
                ),
            ),
        ),
        ComponentType(
            "constant_mesh_gearbox",
            "layshaft gearbox with every pair in mesh and a selector (Problem 6.4)",
            ConstantMeshGearboxParameters,
            lambda p, o, n: ConstantMeshGearbox(p, gear=o["gear"]),
            (_GEAR,),
        ),
        ComponentType(
            "planetary",
            "planetary gear set with one member held (Problem 6.6)",
            PlanetaryParameters,
            lambda p, o, n: PlanetaryGearSet(p, fixed=o["fixed"], input=o["input"]),
            (
                Option(
                    "fixed",
                    str,
                    Member.CARRIER.value,
                    "the held member",
                    tuple(m.value for m in Member),
                ),
                Option(
                    "input",
                    str,
                    None,
                    "the driving member (default as in Problem 6.6)",
                    tuple(m.value for m in Member),
                ),
            ),
        ),
        ComponentType(
            "shaft",
            "propeller shaft or driveshaft: spring, damping, end inertia (section 6.3.4)",
            ShaftParameters,
            _make_shaft,
            (
                Option(
                    "role",
                    str,
                    "drive",
                    "'drive' (symbols k_S, ...; values from [driveshaft]) or 'propeller' "
                    "(symbols k_P, ...)",
                    ("drive", "propeller"),
                ),
                Option("rigid", bool, False, "leave out the spring"),
            ),
            _shaft_defaults,
        ),
        ComponentType(
            "final_drive",
            "final-drive ratio with pinion, crownwheel and output inertias (section 6.3.5)",
            FinalDriveParameters,
            lambda p, o, n: FinalDrive(p, split=o["split"]),
            (
                Option(
                    "split",
                    bool,
                    False,
                    "a differential with left and right outputs; the components after it "
                    "are built once per side and join at the last one",
                ),
            ),
            _section("final_drive"),
        ),
        ComponentType(
            "wheel",
            "wheel inertia, radius and tyre compliance (section 6.3.6, Fig 6.15)",
            WheelParameters,
            lambda p, o, n: Wheel(p, compliant_tyre=o["compliant_tyre"]),
            (Option("compliant_tyre", bool, True, "tyre spring when a stiffness is given"),),
            _section("wheel"),
        ),
        ComponentType(
            "vehicle",
            "vehicle body: mass and road loads (section 6.3.7, Fig 6.16)",
            VehicleBodyParameters,
            lambda p, o, n: VehicleBody(p),
            (),
            _section("vehicle"),
        ),
    )
}
"""Type name -> :class:`ComponentType`, in driveline order."""


def component_type_names() -> list[str]:
    """The type names a custom driveline may use."""
    return list(COMPONENT_TYPES)


def component_type(name: str) -> ComponentType:
    """The type of a name.

    Raises
    ------
    ParameterError
        For an unknown name; the message lists close matches and every type.
    """
    try:
        return COMPONENT_TYPES[name]
    except (KeyError, TypeError):
        names = component_type_names()
        close = difflib.get_close_matches(str(name), names, n=2)
        hint = f"; did you mean {', '.join(close)}?" if close else ""
        raise _error(
            "type", f"unknown component type {name!r}{hint} (allowed: {', '.join(names)})"
        ) from None
