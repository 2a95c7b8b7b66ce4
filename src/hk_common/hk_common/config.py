"""Declarative, validated configuration shared by the cores and their ROS nodes.

A core's configuration is a frozen dataclass whose fields are declared with :func:`param`. The same declaration
gives the default, the description and the allowed range to three users: :func:`build` (a mapping from a YAML file
or a dict), the ROS node (``declare_parameter`` with a descriptor) and the documentation. Cross-field rules live in
the dataclass's ``validate`` method and raise :class:`ConfigError`.
"""
from __future__ import annotations

import dataclasses
import difflib
import math
import typing
from collections.abc import Mapping, Sequence


class ConfigError(ValueError):
    """A configuration value is unknown, of the wrong type or out of range. The message names the key."""


def param(default, description: str, *, lo=None, hi=None, lo_open: bool = False, choices=None,
          length: int | None = None, multiple_of: int | None = None, read_only: bool = False, repeats: bool = False):
    """Declare one configuration field.

    lo/hi bound a number (or every entry of a number list); lo_open makes the lower bound strict. choices restricts
    a string. length fixes the length of a list, multiple_of requires its length to be a multiple of a number.
    read_only: set at start only (a node refuses a run-time change). repeats: a list of names that may name one
    entry more than once (a name per item of another list); a list of names is of distinct names otherwise.
    """
    meta = dict(description=description, lo=lo, hi=hi, lo_open=lo_open, choices=choices, length=length,
                multiple_of=multiple_of, read_only=read_only, repeats=repeats)
    return dataclasses.field(default=default, metadata=meta)


@dataclasses.dataclass(frozen=True)
class FieldSpec:
    name: str
    kind: type  # float, int, bool, str, or tuple (a list of entries of type elem: float, int or str)
    default: object
    description: str
    lo: float | None
    hi: float | None
    lo_open: bool
    choices: tuple | None
    length: int | None
    multiple_of: int | None
    elem: type = float
    read_only: bool = False
    repeats: bool = False

    def describe_range(self) -> str:
        parts = []
        if self.lo is not None or self.hi is not None:
            lo = "-inf" if self.lo is None else f"{self.lo:g}"
            hi = "inf" if self.hi is None else f"{self.hi:g}"
            parts.append(f"{'(' if self.lo_open else '['}{lo}, {hi}]")
        if self.choices:
            parts.append("one of " + ", ".join(map(str, self.choices)))
        if self.length:
            parts.append(f"length {self.length}")
        if self.multiple_of:
            parts.append(f"length a multiple of {self.multiple_of}")
        return "; ".join(parts)


def specs(cls) -> list[FieldSpec]:
    """The field declarations of a configuration dataclass, in declaration order."""
    hints = typing.get_type_hints(cls)
    out = []
    for f in dataclasses.fields(cls):
        hint = hints[f.name]
        kind = tuple if typing.get_origin(hint) is tuple else hint
        elem = typing.get_args(hint)[0] if kind is tuple else float
        m = f.metadata
        out.append(FieldSpec(f.name, kind, f.default, m.get("description", ""), m.get("lo"), m.get("hi"),
                             m.get("lo_open", False), m.get("choices"), m.get("length"), m.get("multiple_of"),
                             elem, m.get("read_only", False), m.get("repeats", False)))
    return out


def _check_number(spec: FieldSpec, value, where: str) -> None:
    if not math.isfinite(value):
        raise ConfigError(f"{where}: '{spec.name}' must be finite, got {value!r}")
    if spec.lo is not None and (value < spec.lo or (spec.lo_open and value == spec.lo)):
        raise ConfigError(f"{where}: '{spec.name}' = {value!r} is out of range {spec.describe_range()}")
    if spec.hi is not None and value > spec.hi:
        raise ConfigError(f"{where}: '{spec.name}' = {value!r} is out of range {spec.describe_range()}")


def coerce(spec: FieldSpec, value, where: str = "config", strict: bool = False):
    """Check one value against its declaration and return it in its canonical type. ``strict`` refuses an
    integer where a float is declared, as typed ROS parameters do (write 1300.0, not 1300)."""
    def wrong(expected):
        return ConfigError(f"{where}: '{spec.name}' must be {expected}, got {type(value).__name__} {value!r}")

    if spec.kind is bool:
        if not isinstance(value, bool):
            raise wrong("true or false")
        return value
    if spec.kind is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise wrong("an integer")
        _check_number(spec, value, where)
        return value
    if spec.kind is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise wrong("a number")
        if strict and isinstance(value, int):
            raise wrong(f"a floating-point number (ROS parameters are typed: write {value}.0)")
        value = float(value)
        _check_number(spec, value, where)
        return value
    if spec.kind is str:
        if not isinstance(value, str):
            raise wrong("a string")
        if spec.choices and value not in spec.choices:
            raise ConfigError(f"{where}: '{spec.name}' = {value!r} is not {spec.describe_range()}")
        return value
    # a list of numbers or of names
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence) and not hasattr(value, "tolist"):
        raise wrong("a list of names" if spec.elem is str else "a list of numbers")
    items = list(value.tolist() if hasattr(value, "tolist") else value)
    if spec.elem is str:
        if any(not isinstance(v, str) or not v for v in items):
            raise wrong("a list of non-empty names")
        if len(set(items)) != len(items) and not spec.repeats:
            raise ConfigError(f"{where}: '{spec.name}' must not name one entry twice, got {items}")
    elif spec.elem is int:
        if any(isinstance(v, bool) or not isinstance(v, int) for v in items):
            raise wrong("a list of integers")
    elif any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in items):
        raise wrong("a list of numbers")
    elif strict and any(isinstance(v, int) for v in items):
        raise wrong("a list of floating-point numbers (ROS parameters are typed: write 1.0, not 1)")
    if spec.length is not None and len(items) != spec.length:
        raise ConfigError(f"{where}: '{spec.name}' must have {spec.length} entries, got {len(items)}")
    if spec.multiple_of and (not items or len(items) % spec.multiple_of):
        raise ConfigError(f"{where}: '{spec.name}' must have a non-zero multiple of {spec.multiple_of} entries, "
                          f"got {len(items)}")
    items = tuple(spec.elem(v) for v in items)
    if spec.elem is not str:
        for v in items:
            _check_number(spec, v, where)
    return items


def nearest(unknown: list[str], known) -> str:
    """A hint naming the ``known`` name nearest to the first of ``unknown`` that is close to one ("" if none is)."""
    for name in unknown:
        close = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
        if close:
            return f" (did you mean '{close[0]}' for '{name}'?)" if len(unknown) > 1 else \
                f" (did you mean '{close[0]}'?)"
    return ""


def build(cls, mapping: Mapping | None = None, where: str = "config", strict: bool = False):
    """Make a validated ``cls`` from a mapping; unknown keys, wrong types and bad values raise ConfigError.

    A class whose fields depend on one of its values (its ``DISCRIMINATOR`` key; hk_sim's SimConfig: the body)
    says through ``resolve(mapping)`` which class holds them."""
    mapping = dict(mapping or {})
    cls = resolved(cls, mapping, where, strict)
    by_name = {s.name: s for s in specs(cls)}
    unknown = sorted(set(mapping) - set(by_name))
    if unknown:
        raise ConfigError(f"{where}: unknown key(s) {', '.join(map(repr, unknown))}{nearest(unknown, by_name)}; "
                          f"known keys: {', '.join(by_name)}")
    values = {name: coerce(by_name[name], v, where, strict) for name, v in mapping.items()}
    cfg = cls(**values)
    validate = getattr(cfg, "validate", None)
    if validate is not None:
        try:
            validate()
        except ConfigError as err:
            raise ConfigError(f"{where}: {err}") from None
    return cfg


def resolved(cls, mapping: Mapping, where: str = "config", strict: bool = False):
    """``cls``, or for a class with a DISCRIMINATOR the class its value in ``mapping`` chooses."""
    key = getattr(cls, "DISCRIMINATOR", None)
    if key is None:
        return cls
    spec = next(s for s in specs(cls) if s.name == key)
    values = {key: coerce(spec, mapping[key], where, strict)} if key in mapping else {}
    try:
        return cls.resolve(values)
    except ConfigError as err:
        raise ConfigError(f"{where}: {err}") from None


def updated(cfg, changes: Mapping, where: str = "config"):
    """A validated copy of ``cfg`` with ``changes`` applied; ``cfg`` itself is left as it was."""
    return build(type(cfg), {**as_dict(cfg), **dict(changes)}, where)


def as_dict(cfg) -> dict:
    """The configuration as a plain dict of YAML-friendly values (tuples become lists)."""
    return {f.name: list(v) if isinstance(v := getattr(cfg, f.name), tuple) else v
            for f in dataclasses.fields(cfg)}
