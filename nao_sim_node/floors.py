"""Named floor materials for the world: lateral friction and, for soft floors, contact softness.

Bullet multiplies the two bodies' lateral frictions, so the robot's links are set to 1.0 and the
floor carries the material's coefficient (walk facts trap 5). Values are the dry rubber-sole
coefficients suggested by the project brief; the paper only says its coefficients were measured.
"""
from __future__ import annotations

from dataclasses import dataclass, replace
import math


@dataclass(frozen=True)
class FloorMaterial:
    name: str
    lateral_friction: float                 # Coulomb coefficient sole/floor (robot side is 1.0)
    contact_stiffness: float | None = None  # N/m per contact point; None = Bullet's rigid contact
    contact_damping: float | None = None    # N s/m per contact point; set together with stiffness
    note: str = ""

    def __post_init__(self) -> None:
        if not (math.isfinite(self.lateral_friction) and self.lateral_friction > 0.0):
            raise ValueError(f"lateral_friction must be a finite number > 0, got {self.lateral_friction!r}")
        if (self.contact_stiffness is None) != (self.contact_damping is None):
            raise ValueError("contact_stiffness and contact_damping must be given together (or both None)")
        if self.contact_stiffness is not None and not (self.contact_stiffness > 0 and self.contact_damping > 0):
            raise ValueError("contact_stiffness and contact_damping must be > 0")


FLOORS: dict[str, FloorMaterial] = {
    "artificial_turf": FloorMaterial("artificial_turf", 1.0, note="grippy fibres; the RoboCup SPL field"),
    # Carpet: a soft contact that sinks ~1 mm under the standing robot (8 sole corner contacts).
    "carpet": FloorMaterial("carpet", 0.85, contact_stiffness=1.0e4, contact_damping=200.0,
                            note="short-pile office carpet, slightly soft"),
    "linoleum": FloorMaterial("linoleum", 0.6, note="smooth, rigid"),
    "parquet": FloorMaterial("parquet", 0.45, note="varnished wood, the slipperiest named floor"),
}
CUSTOM = "custom"


def floor_names() -> tuple[str, ...]:
    return tuple(FLOORS) + (CUSTOM,)


def floor_material(name: str = "carpet", friction: float | None = None) -> FloorMaterial:
    """The named material; friction overrides its coefficient. name 'custom' needs friction (rigid)."""
    if name == CUSTOM:
        if friction is None:
            raise ValueError("floor 'custom' needs friction=<coefficient > 0>")
        return FloorMaterial(CUSTOM, float(friction), note="custom friction, rigid contact")
    if name not in FLOORS:
        raise ValueError(f"floor {name!r} unknown; valid floors: {', '.join(floor_names())}")
    material = FLOORS[name]
    return material if friction is None else replace(material, lateral_friction=float(friction))
