"""Typed run configurations read from YAML with command-line overrides.

A config file is a YAML mapping of the dataclass's fields (nested mappings for
nested dataclasses).  Overrides are ``key=value`` strings, ``key`` dotted for
nested fields (``ppo.learning_rate=1e-4``), ``value`` parsed as one YAML
scalar or flow collection with the safe loader — no ``eval``.  Unknown keys
and wrongly typed values raise ``ValueError`` naming the key.
"""

from __future__ import annotations

import dataclasses
import os
import types
import typing
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import yaml

__all__ = ["from_mapping", "load_config", "merge_mappings", "parse_overrides", "to_mapping"]

T = TypeVar("T")


class _Override:
    """An override's value as parsed, with the text it came from (kept for ``str`` fields)."""

    __slots__ = ("parsed", "text")

    def __init__(self, parsed: Any, text: str) -> None:
        self.parsed, self.text = parsed, text


def _convert(value: Any, tp: Any, key: str) -> Any:
    """``value`` checked against (and converted to) type hint ``tp``; ``key`` names it in errors.

    Unions try their members in order; dataclasses are built from mappings
    (:func:`from_mapping`); lists and tuples convert item by item; ``bool``,
    ``int``, ``float`` and ``str`` are checked strictly (a bool is no number);
    other hints pass the value through.
    """
    if isinstance(value, _Override):
        value = value.text if tp is str else value.parsed
    origin = typing.get_origin(tp)
    if tp is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        return _convert_union(value, typing.get_args(tp), key)
    if isinstance(tp, type) and dataclasses.is_dataclass(tp):
        return _convert_dataclass(value, tp, key)
    if origin in (list, tuple, Sequence) or tp in (list, tuple):
        return _convert_sequence(value, tp, origin, key)
    if origin in (dict, Mapping) or tp is dict:
        if not isinstance(value, Mapping):
            raise ValueError(f"{key}: expected a mapping, got {value!r}")
        return dict(value)
    scalar = _SCALARS.get(tp) if isinstance(tp, type) else None
    return value if scalar is None else scalar(value, key)


def _convert_union(value: Any, args: tuple[Any, ...], key: str) -> Any:
    """The first member of a union that accepts ``value`` (``None`` for an optional)."""
    if value is None and type(None) in args:
        return None
    errors = []
    for a in args:
        if a is type(None):
            continue
        try:
            return _convert(value, a, key)
        except ValueError as exc:
            errors.append(str(exc))
    raise ValueError(errors[0] if errors else f"{key}: invalid value {value!r}")


def _convert_dataclass(value: Any, tp: type, key: str) -> Any:
    """An instance of dataclass ``tp``: ``value`` itself, or built from a mapping."""
    if isinstance(value, tp):
        return value
    if not isinstance(value, Mapping):
        raise ValueError(f"{key}: expected a mapping, got {value!r}")
    return from_mapping(tp, value, prefix=f"{key}.")


def _convert_sequence(value: Any, tp: Any, origin: Any, key: str) -> list[Any] | tuple[Any, ...]:
    """A list (or a tuple, for a tuple hint) with each item converted to the item type."""
    if isinstance(value, str) or not isinstance(value, Sequence):
        raise ValueError(f"{key}: expected a list, got {value!r}")
    args = typing.get_args(tp)
    inner = args[0] if args else Any
    items = [_convert(v, inner, f"{key}[{i}]") for i, v in enumerate(value)]
    return tuple(items) if origin is tuple or tp is tuple else items


def _to_bool(value: Any, key: str) -> bool:
    """``value`` if it is a bool (no 0/1, no strings)."""
    if not isinstance(value, bool):
        raise ValueError(f"{key}: expected true or false, got {value!r}")
    return value


def _to_int(value: Any, key: str) -> int:
    """``value`` if it is an integer; an integral float becomes an int; a bool is refused."""
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        raise ValueError(f"{key}: expected an integer, got {value!r}")
    return value


def _to_float(value: Any, key: str) -> float:
    """An int or float as a float; a bool is refused."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{key}: expected a number, got {value!r}")
    return float(value)


def _to_str(value: Any, key: str) -> str:
    """A string, or the text of a number (a file's ``name: 1.5`` is read as a float)."""
    if not isinstance(value, (str, int, float)) or isinstance(value, bool):
        raise ValueError(f"{key}: expected a string, got {value!r}")
    return str(value)


#: The strict scalar conversions of :func:`_convert`, by type hint.
_SCALARS: dict[type, Callable[[Any, str], Any]] = {
    bool: _to_bool,
    int: _to_int,
    float: _to_float,
    str: _to_str,
}


def from_mapping(cls: type[T], data: Mapping[str, Any], prefix: str = "") -> T:
    """Build dataclass ``cls`` from a mapping, checking keys and types."""
    if not isinstance(data, Mapping):
        raise ValueError(f"{prefix or 'config'}: expected a mapping, got {type(data).__name__}")
    hints = typing.get_type_hints(cls)
    names = {f.name for f in dataclasses.fields(cls) if f.init}  # type: ignore[arg-type]
    unknown = set(data) - names
    if unknown:
        raise ValueError(
            f"unknown config keys {sorted(prefix + k for k in unknown)}; "
            f"valid: {sorted(prefix + n for n in names)}"
        )
    kw = {k: _convert(v, hints[k], prefix + k) for k, v in data.items()}
    return cls(**kw)


def to_mapping(obj: Any) -> Any:
    """A dataclass as plain YAML-safe data (tuples become lists)."""
    if dataclasses.is_dataclass(obj):
        return {f.name: to_mapping(getattr(obj, f.name)) for f in dataclasses.fields(obj)}
    if isinstance(obj, Mapping):
        return {str(k): to_mapping(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [to_mapping(v) for v in obj]
    if isinstance(obj, Path):
        return str(obj)
    return obj


def parse_overrides(items: Sequence[str], *, keep_text: bool = False) -> dict[str, Any]:
    """``["a=1", "ppo.lr=1e-4"]`` -> ``{"a": 1, "ppo": {"lr": 0.0001}}`` (safe YAML values).

    With ``keep_text`` (as :func:`load_config` uses it) scalar values keep the
    text they were given, so a ``str`` field set to ``2024.10`` stays
    ``"2024.10"``.
    """
    out: dict[str, Any] = {}
    for item in items:
        if "=" not in item:
            raise ValueError(f"override {item!r} must look like key=value")
        key, raw = item.split("=", 1)
        key = key.strip()
        if not key:
            raise ValueError(f"override {item!r} has an empty key")
        try:
            value = yaml.safe_load(raw) if raw.strip() else ""
        except yaml.YAMLError as exc:
            raise ValueError(f"override {key}: cannot parse {raw!r}: {exc}") from exc
        # YAML 1.1 reads "1e-4" as a string; accept it as a number
        if isinstance(value, str):
            try:
                value = float(value) if any(c in value.lower() for c in ".e") else value
            except ValueError:
                pass
        node = out
        parts = key.split(".")
        for p in parts[:-1]:
            node = node.setdefault(p, {})
            if not isinstance(node, dict):
                raise ValueError(f"override {key}: {p} is not a mapping")
        plain = raw.strip()
        scalar = not plain.startswith(("[", "{"))
        node[parts[-1]] = _Override(value, plain) if (scalar and keep_text) else value
    return out


def merge_mappings(base: Mapping[str, Any], extra: Mapping[str, Any]) -> dict[str, Any]:
    """``base`` updated by ``extra``, nested mappings merged key by key (neither is changed)."""
    out = dict(base)
    for k, v in extra.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_mappings(out[k], v)
        else:
            out[k] = v
    return out


def load_config(
    cls: type[T], path: str | os.PathLike[str] | None = None, overrides: Sequence[str] = ()
) -> T:
    """Defaults of ``cls``, updated by the YAML file ``path`` and then by ``overrides``."""
    data: dict[str, Any] = to_mapping(cls())
    if path is not None:
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"config file not found: {p}")
        try:
            loaded = yaml.safe_load(p.read_text(encoding="utf-8")) or {}
        except (OSError, yaml.YAMLError) as exc:
            raise ValueError(f"cannot read config {p}: {exc}") from exc
        if not isinstance(loaded, Mapping):
            raise ValueError(f"config {p} must be a mapping")
        unknown = set(loaded) - set(data)
        if unknown:
            raise ValueError(f"unknown config keys {sorted(unknown)} in {p}; valid: {sorted(data)}")
        data = merge_mappings(data, loaded)
    data = merge_mappings(data, parse_overrides(overrides, keep_text=True))
    return from_mapping(cls, data)
