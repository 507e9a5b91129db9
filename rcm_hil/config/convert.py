"""Strict conversion of plain YAML data into typed frozen dataclasses, and back.

Rules (docs/conventions.md): an unknown key, a missing key, a wrong type, a value outside the
field's `metadata` "min"/"max" or a non-finite number is a `ConfigError` naming the source file,
the key path and the reason. A field typed as a union of dataclasses is a component written
`{type: <TYPE>, params: {...}}`, where TYPE is the dataclass's `TYPE` class variable; an
`Annotated[..., Members(load)]` field is such a union of the dataclasses `load()` gives when the
configuration is read (the controllers the entry points declare); a union of plain values
(`int | Literal["absolute"]`) takes the first member the value fits. A mapping
`{include: <file>}` reads that file (relative to the including one) in its place, and errors
inside it name that file; `{include: <file>, set: {key.path: value}}` also changes values of it.
"""

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from typing import Annotated, Any, Literal, Union, get_args, get_origin, get_type_hints

from rcm_hil.config.errors import ConfigError

_NONE = type(None)


def _join(path: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{path}[{key}]"
    return f"{path}.{key}" if path else key


def _describe(value: Any) -> str:
    return f"{type(value).__name__} {value!r}" if not isinstance(value, dict) else "a mapping"


@dataclasses.dataclass(frozen=True, slots=True)
class Members:
    """`Annotated` metadata of a union field whose member dataclasses are known only when a
    configuration is read: `load()` gives them (it may raise a `ConfigError`)."""

    load: typing.Callable[[], tuple[type, ...]]


Include = typing.Callable[[str, str], tuple[Any, str]]
"""(file as written, including source) → (its data, its source name)."""


class _Converter:
    def __init__(self, source: str, include: Include | None) -> None:
        self.source = source
        self.include = include

    def fail(self, path: str, reason: str) -> typing.NoReturn:
        raise ConfigError(self.source, path, reason)

    def convert(self, tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> Any:
        if (inclusion := self.included(value, path)) is not None:
            return inclusion[0].convert(tp, inclusion[1], path, meta)
        origin = get_origin(tp)
        if origin is Annotated:
            base, *extras = get_args(tp)
            members = [x for x in extras if isinstance(x, Members)]
            if members:
                return self.component(members[0].load(), value, path)
            return self.convert(base, value, path, meta)
        if dataclasses.is_dataclass(tp):
            return self.dataclass(tp, value, path)
        if origin in (Union, types.UnionType):
            return self.union(tp, value, path, meta)
        if origin is Literal:
            if value not in get_args(tp):
                choices = ", ".join(repr(a) for a in get_args(tp))
                self.fail(path, f"{value!r} is not one of {choices}")
            return value
        if origin is tuple:
            return self.tuple(tp, value, path, meta)
        if tp is bool:
            if not isinstance(value, bool):
                self.fail(path, f"expected true or false, got {_describe(value)}")
            return value
        if tp is int:
            if isinstance(value, bool) or not isinstance(value, int):
                self.fail(path, f"expected an integer, got {_describe(value)}")
            return self.in_range(value, path, meta)
        if tp is float:
            if isinstance(value, bool) or not isinstance(value, int | float):
                self.fail(path, f"expected a number, got {_describe(value)}")
            if not math.isfinite(value):
                self.fail(path, f"{value} is not a finite number")
            return self.in_range(float(value), path, meta)
        if tp is str:
            if not isinstance(value, str):
                self.fail(path, f"expected a string, got {_describe(value)}")
            return value
        raise TypeError(f"unsupported configuration type {tp!r} at {path}")

    def in_range(self, value: float, path: str, meta: Mapping[str, Any]) -> Any:
        low, high = meta.get("min"), meta.get("max")
        if low is not None and value < low:
            self.fail(path, f"{value} is below the minimum {low}")
        if high is not None and value > high:
            self.fail(path, f"{value} is above the maximum {high}")
        return value

    def tuple(self, tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> tuple:
        if not isinstance(value, list | tuple):
            self.fail(path, f"expected a list, got {_describe(value)}")
        args = get_args(tp)
        if len(args) == 2 and args[1] is Ellipsis:
            item_types = (args[0],) * len(value)
        else:
            item_types = args
            if len(value) != len(args):
                self.fail(path, f"expected {len(args)} items, got {len(value)}")
        return tuple(
            self.convert(t, v, _join(path, i), meta)
            for i, (t, v) in enumerate(zip(item_types, value, strict=True))
        )

    def union(self, tp: Any, value: Any, path: str, meta: Mapping[str, Any]) -> Any:
        members = [a for a in get_args(tp) if a is not _NONE]
        if value is None:
            if _NONE in get_args(tp):
                return None
            self.fail(path, "a value is required")
        if len(members) == 1:
            return self.convert(members[0], value, path, meta)
        if not any(dataclasses.is_dataclass(m) for m in members):
            return self.plain_union(members, value, path, meta)
        if not all(dataclasses.is_dataclass(m) for m in members):
            raise TypeError(f"unsupported union {tp!r} at {path}")
        return self.component(members, value, path)

    def component(self, members: typing.Sequence[type], value: Any, path: str) -> Any:
        """The one of the `members` dataclasses that {type: TYPE, params: {...}} names."""
        by_type = {m.TYPE: m for m in members}  # type: ignore[attr-defined]
        if not isinstance(value, dict):
            self.fail(path, f"expected {{type: ..., params: {{...}}}}, got {_describe(value)}")
        extra = set(value) - {"type", "params"}
        if extra:
            self.fail(_join(path, sorted(extra)[0]), "unknown key (a component has type, params)")
        kind = value.get("type")
        if kind not in by_type:
            self.fail(_join(path, "type"), f"{kind!r} is not one of {', '.join(sorted(by_type))}")
        return self.dataclass(by_type[kind], value.get("params") or {}, _join(path, "params"))

    def plain_union(
        self, members: list[Any], value: Any, path: str, meta: Mapping[str, Any]
    ) -> Any:
        """The first of the plain `members` (`int | Literal["absolute"]`) that takes `value`;
        refused by all, the error gives each one's reason."""
        reasons = []
        for member in members:
            try:
                return self.convert(member, value, path, meta)
            except ConfigError as error:
                reasons.append(error.reason)
        self.fail(path, "; or ".join(reasons))

    def included(self, value: Any, path: str) -> "tuple[_Converter, Any] | None":
        """(converter of the included file, its data with the node's `set` values applied)
        when `value` is {include: file, set: {key.path: value}}."""
        if not (_is_include(value) and self.include):
            return None
        if not isinstance(value["include"], str):
            self.fail(_join(path, "include"), "expected a file name")
        overrides = value.get("set", {})
        if not isinstance(overrides, dict):
            self.fail(_join(path, "set"), "expected a mapping of key.path: value")
        data, source = self.include(value["include"], self.source)
        for key_path, override in overrides.items():
            if not isinstance(data, dict | list):  # a list's items by number: drives.1.…
                self.fail(path, f"{source} is neither a mapping nor a list, nothing to set")
            try:
                set_path(data, str(key_path).split("."), override, self.source)
            except ConfigError as bad:
                self.fail(_join(_join(path, "set"), bad.key_path), bad.reason)
        return _Converter(source, self.include), data

    def dataclass(self, cls: type, value: Any, path: str) -> Any:
        if (inclusion := self.included(value, path)) is not None:
            return inclusion[0].dataclass(cls, inclusion[1], path)
        if not isinstance(value, dict):
            self.fail(path or "(top level)", f"expected a mapping, got {_describe(value)}")
        fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
        unknown = [k for k in value if k not in fields]
        if unknown:
            known = ", ".join(fields)
            self.fail(_join(path, str(unknown[0])), f"unknown key (known keys: {known})")
        hints = get_type_hints(cls, include_extras=True)
        kwargs = {}
        for name, field in fields.items():
            if name in value:
                kwargs[name] = self.convert(
                    hints[name], value[name], _join(path, name), field.metadata
                )
            elif (
                field.default is dataclasses.MISSING
                and field.default_factory is dataclasses.MISSING
            ):
                self.fail(_join(path, name), "missing required key")
        try:
            return cls(**kwargs)
        except (ValueError, TypeError) as exc:
            self.fail(path or "(top level)", str(exc))


def from_data(
    cls: type, data: Any, source: str, path: str = "", include: Include | None = None
) -> Any:
    """An instance of dataclass `cls` from plain data (as YAML gives it)."""
    return _Converter(source, include).dataclass(cls, data, path)


def to_data(value: Any) -> Any:
    """Plain data (dicts, lists, scalars) of a configuration value; `from_data` inverts it.

    A dataclass with a `TYPE` class variable is written as a component {type, params}.
    """
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        plain = {
            f.name: to_data(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init
        }
        kind = getattr(type(value), "TYPE", None)
        return {"type": kind, "params": plain} if kind is not None else plain
    if isinstance(value, tuple | list):
        return [to_data(v) for v in value]
    return value


def _is_include(value: Any) -> bool:
    return isinstance(value, dict) and "include" in value and set(value) <= {"include", "set"}


def set_path(node: Any, keys: list[str], value: Any, source: str) -> None:
    """Set `value` at the key path `keys` below mapping `node` (a number indexes a list). An
    `{include: file}` on the way keeps the rest of the path in its `set` mapping, applied when
    that file is read, so that errors in the file still name it."""
    for depth, key in enumerate(keys):
        if isinstance(node, list) and key.isdigit() and int(key) < len(node):
            key = int(key)
        elif isinstance(node, dict) and key == "params" and "type" in node:
            node.setdefault("params", {})  # a component given by its type alone
        elif not isinstance(node, dict) or (key not in node and depth < len(keys) - 1):
            raise ConfigError(source, ".".join(keys[: depth + 1]), "no such key")
        if depth == len(keys) - 1:
            node[key] = value
            return
        node = node[key]
        if _is_include(node):
            node.setdefault("set", {})[".".join(keys[depth + 1 :])] = value
            return


def apply_override(data: dict, assignment: str, parse: typing.Callable[[str], Any]) -> None:
    """Apply `key.path=value` (value parsed by `parse`) to nested mappings in place."""
    key_path, sep, text = assignment.partition("=")
    if not sep or not key_path:
        raise ConfigError("--set", assignment, "expected key.path=value")
    set_path(data, key_path.split("."), parse(text), "--set")
