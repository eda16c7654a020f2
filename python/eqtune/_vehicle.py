"""A vehicle built in Python: dataclasses with the problem file's keys (docs/problem-format.md),
written as a problem file that the library reads and validates like any other, so that the
defaults and the rules stay the library's. A field left at None is not written: the library's
default applies (or, for a required key, its message says what is missing)."""
import dataclasses
import math
from dataclasses import dataclass, field
from typing import List, Optional


@dataclass
class Damping:
    model: str                           # "loss_factor", "kelvin_voigt", "modal_ratio"
    value: float
    reference_Hz: Optional[float] = None  # modal_ratio only


@dataclass
class Body:
    length_m: float
    mass_kg: float
    bending_stiffness_Nm2: float
    damping: Damping


@dataclass
class Suspension:
    stiffness_N_m: float
    damping_Ns_m: float


@dataclass
class Bogies:
    positions_m: List[float]
    mass_kg: float
    wheelset_half_spacing_m: float
    primary: Suspension
    secondary: Suspension


@dataclass
class Equipment:
    name: str
    mass_kg: float
    position_m: float
    length_m: Optional[float] = None
    mount: Optional[str] = None          # "rigid" (default) or "elastic"
    frequency_Hz: Optional[float] = None
    damping_ratio: Optional[float] = None
    stiffness_N_m: Optional[float] = None   # in place of frequency_Hz
    damping_Ns_m: Optional[float] = None    # in place of damping_ratio


@dataclass
class Excitation:
    coherent: Optional[bool] = None
    speed_kmh: Optional[float] = None


@dataclass
class Vehicle:
    body: Body
    bogies: Bogies
    equipment: List[Equipment] = field(default_factory=list)
    excitation: Excitation = field(default_factory=lambda: Excitation(coherent=True))


def _value(v, key):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError("%s: found %r, expected a finite number" % (key, v))
        return repr(v)
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, dict):
        return "{ " + " ".join("%s = %s;" % (k, _value(x, key + "." + k))
                               for k, x in v.items() if x is not None) + " }"
    if isinstance(v, (list, tuple)):
        items = [_value(x, "%s[%d]" % (key, i)) for i, x in enumerate(v)]
        # libconfig: an array [ ] holds scalars only; groups and arrays go in a list ( )
        if not v or any(isinstance(x, (dict, list, tuple)) or hasattr(x, "__len__") and
                        not isinstance(x, str) for x in v):
            return "(\n  " + ",\n  ".join(items) + "\n)" if items else "()"
        return "[" + ", ".join(items) + "]"
    if hasattr(v, "tolist"):  # NumPy scalars and arrays
        return _value(v.tolist(), key)
    raise ValueError("%s: found a %s, expected a number, bool, str, list or dict"
                     % (key, type(v).__name__))


def _plain(v):
    """Dataclasses as dicts without the None fields."""
    if dataclasses.is_dataclass(v):
        return {f.name: _plain(getattr(v, f.name)) for f in dataclasses.fields(v)
                if getattr(v, f.name) is not None}
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items() if x is not None}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def problem_text(vehicle, **sections):
    """The problem file of `vehicle` with the other top-level sections (analysis, optimize,
    track, comfort, ...) given as dicts of their keys."""
    top = _plain(vehicle)
    for name, sec in sections.items():
        if sec is not None:
            top[name] = _plain(sec)
    lines = ["# written by eqtune (Python) from a Vehicle"]
    for k, v in top.items():
        lines.append("%s = %s;" % (k, _value(v, k)))
    return "\n".join(lines) + "\n"
