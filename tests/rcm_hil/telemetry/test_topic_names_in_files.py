"""Every file that names a topic names one of the names' home (rcm_hil.telemetry.keys): the
Foxglove layout (each panel's topic, and the field its message path starts with in the
topic's schema) and the documents (each topic, MCAP channel, run key or schema they spell)."""

import json
import re
from pathlib import Path

import pytest

from rcm_hil.recording.schemas import SCHEMAS
from rcm_hil.telemetry import keys

ROOT = Path(__file__).resolve().parents[3]
LAYOUT = ROOT / "configs" / "foxglove" / "rcm-hil.json"
DOCUMENTS = sorted([ROOT / "README.md", *(ROOT / "docs").glob("*.md")])
# Foxglove panel settings that name a topic or a message path ("/topic.field[0]").
_PATH_SETTINGS = ("value", "topicToRender", "topicPath", "diffTopicPath")
# Backticked absolute names in prose that are file system paths, not channels.
_FILE_SYSTEM = ("/tmp/", "/dev/", "/proc/", "/sys/", "/usr/", "/etc/", "/home/", "/opt/")
_PLACEHOLDER = re.compile(r"<[^<>/]+>")


def _paths(node: object):
    if isinstance(node, dict):
        for name, value in node.items():
            if name in _PATH_SETTINGS and isinstance(value, str) and value:
                yield value
            else:
                yield from _paths(value)
    elif isinstance(node, list):
        for value in node:
            yield from _paths(value)


def _layout_paths() -> list[str]:
    return list(_paths(json.loads(LAYOUT.read_text(encoding="utf-8"))))


def test_the_layout_names_topics():
    assert len(_layout_paths()) > 10  # the walk finds the panels' paths


@pytest.mark.parametrize("path", sorted(set(_layout_paths())))
def test_every_topic_of_the_foxglove_layout_is_a_topic_of_the_home(path):
    channel, _, fields = path.partition(".")
    parsed = keys.parse_channel(channel)
    assert parsed is not None, f"{LAYOUT.name}: {channel} is no topic of rcm_hil.telemetry.keys"
    schema = parsed[0].schema
    assert schema is not None, f"{LAYOUT.name}: {channel} is not recorded as messages"
    if fields:
        field = re.match(r"[A-Za-z_]\w*", fields)
        assert field is not None and field[0] in SCHEMAS[schema]["properties"], (
            f"{LAYOUT.name}: {path}: no field {fields!r} in {schema}"
        )


def _named_in(text: str) -> list[str]:
    """The topic names a document spells: backticked ``/…`` names (not file system paths),
    keys ``rcm/<run-id>/…``, relative keys called a key, and ``--topics`` arguments."""
    names = [
        name
        for name in re.findall(r"`(/[^`\s]+)`", text)
        if not name.startswith(_FILE_SYSTEM) and name != "/"
    ]
    names += ["/" + key for key in re.findall(r"`rcm/<run-id>/([^`\s]+)`", text)]
    names += ["/" + key for key in re.findall(r"`([^`\s/][^`\s]*)` key\b", text)]
    names += re.findall(r"--topics\s+(/\S+)", text)
    return names


def _document_names() -> list[tuple[str, str]]:
    return [
        (document.relative_to(ROOT).as_posix(), name)
        for document in DOCUMENTS
        for name in _named_in(document.read_text(encoding="utf-8"))
    ]


def test_the_documents_name_topics():
    assert {name for _, name in _document_names()} >= {"/controller/state", "/events"}


@pytest.mark.parametrize(("document", "name"), sorted(set(_document_names())))
def test_every_topic_a_document_names_is_a_topic_of_the_home(document, name):
    # `<node>`, `<channel>`, `<role>` stand for the chunk that varies: a topic's pattern
    pattern = _PLACEHOLDER.sub("*", name)
    known = {topic.channel for topic in keys.TOPICS} | {
        f"/{topic.pattern}" for topic in keys.TOPICS
    }
    known.add(keys.all_keys("r").removeprefix(keys.run_prefix("r")))  # every key of a run
    assert pattern in known or keys.parse_channel(name) is not None, (
        f"{document}: {name} is no topic of rcm_hil.telemetry.keys"
    )


def test_every_schema_a_document_names_is_the_schema_of_a_topic_of_the_home():
    schemas = {topic.schema for topic in keys.TOPICS}
    named = [
        (document.relative_to(ROOT).as_posix(), name)
        for document in DOCUMENTS
        for name in re.findall(r"`((?:rcm_hil|foxglove)\.[A-Z]\w*)`", document.read_text("utf-8"))
    ]
    assert [(document, name) for document, name in named if name not in schemas] == []
