"""YAML reading that refuses what `yaml.safe_load` lets through silently: duplicate keys."""

from pathlib import Path
from typing import Any

import yaml

from rcm_hil.config.errors import ConfigError


class _StrictLoader(yaml.SafeLoader):
    """SafeLoader (no python tags) that also rejects a key given twice in one mapping."""


def _construct_mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
    seen: dict[Any, int] = {}
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"duplicate key {key!r} (first on line {seen[key] + 1})",
                key_node.start_mark,
            )
        seen[key] = key_node.start_mark.line
    return yaml.SafeLoader.construct_mapping(loader, node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)


def parse_yaml(text: str, source: str) -> Any:
    """The YAML document in `text`; `source` names it in errors."""
    try:
        # A SafeLoader subclass: python tags are refused like safe_load refuses them.
        return yaml.load(text, Loader=_StrictLoader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = f"line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ConfigError(source, where, str(exc.problem or exc.context)) from None
    except yaml.YAMLError as exc:
        raise ConfigError(source, "", str(exc)) from None


def read_yaml(path: Path) -> Any:
    """The YAML document of a file."""
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise ConfigError(str(path), "", exc.strerror or str(exc)) from None
    except UnicodeDecodeError:
        raise ConfigError(str(path), "", "not UTF-8 text") from None
    return parse_yaml(text, str(path))
