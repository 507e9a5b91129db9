"""Bad recordings given to `info`, `analyze` and `compare`: a clear one-line message and exit
status 2 when nothing is usable, else the recovered prefix with its loss report; never a
traceback or a hang. Each command reads the whole corpus in a process of its own whose address
space is limited to its baseline (after its imports) plus 64 MiB, so that a length or size a
corrupted file claims (4 GiB) cannot be allocated on trust."""

import json
import struct
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import zstandard
from mcap.reader import make_reader

from tests.rcm_hil.analysis.synthetic_runs import PERIOD, run_metadata, states, write_mcap

pytestmark = pytest.mark.timeout(240)

HEADROOM = 64 << 20  # B of address space above the reader's baseline
FOUR_GIB = 4 << 30
# Runs the given command lines in one interpreter under the address-space limit, each as
# `rcm-hil` would (its exit status is what main returns), and prints what each did as JSON.
LAUNCHER = r"""
import contextlib, io, json, resource, sys, traceback
from rcm_hil.cli.main import main
# what the commands import when they run is part of the reader's baseline (numpy's OpenBLAS
# takes its buffers at import)
import rcm_hil.analysis.comparison, rcm_hil.analysis.html_report, rcm_hil.analysis.run_analysis
import rcm_hil.analysis.text_report, rcm_hil.recording.loader

def address_space():
    with open("/proc/self/status") as status:
        return next(int(l.split()[1]) * 1024 for l in status if l.startswith("VmSize:"))

limit = address_space() + int(sys.argv[2])
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
try:
    bytearray(2 * int(sys.argv[2]))
    effective = False
except MemoryError:
    effective = True
results = []
for argv in json.loads(sys.argv[1]):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = main(argv)
        except SystemExit as exit_:
            code = exit_.code
        except BaseException:
            traceback.print_exc()
            code = "traceback"
    results.append({"code": code, "out": out.getvalue(), "err": err.getvalue()})
print(json.dumps({"limit_effective": effective, "results": results}))
"""


def _chunks(path: Path) -> list[tuple[int, int]]:
    with open(path, "rb") as stream:
        summary = make_reader(stream).get_summary()
    return sorted((c.chunk_start_offset, c.chunk_length) for c in summary.chunk_indexes)


def _records_of(record: bytes) -> bytes:
    """The compressed records of a chunk record: after opcode, length, start and end times,
    uncompressed size and CRC, the compression's name and the records' length."""
    (name_length,) = struct.unpack_from("<I", record, 9 + 28)
    return record[9 + 32 + name_length + 8 :]


def _rebuilt_chunk(record: bytes, uncompressed_size: int, data: bytes) -> bytes:
    """A chunk record (opcode, length, fields) with other records data and size claim."""
    start, end, _, crc = struct.unpack_from("<QQQI", record, 9)
    (name_length,) = struct.unpack_from("<I", record, 9 + 28)
    compression = record[9 + 32 : 9 + 32 + name_length]
    body = (
        struct.pack("<QQQI", start, end, uncompressed_size, crc)
        + struct.pack("<I", len(compression))
        + compression
        + struct.pack("<Q", len(data))
        + data
    )
    return bytes([record[0]]) + struct.pack("<Q", len(body)) + body


def _zstd_claiming(size: int, blocks_of: bytes) -> bytes:
    """A zstd frame whose header says ``size`` bytes (single segment: the decoder would need a
    window that large) with the blocks of a real frame of ``blocks_of`` behind it."""
    real = zstandard.ZstdCompressor(write_content_size=True).compress(blocks_of)
    descriptor = real[4]
    single = (descriptor >> 5) & 1
    fcs = {0: single, 1: 2, 2: 4, 3: 8}[descriptor >> 6]
    header = 5 + (0 if single else 1) + (0, 1, 2, 4)[descriptor & 3] + fcs
    return real[:4] + bytes([0b1110_0000]) + size.to_bytes(8, "little") + real[header:]


@pytest.fixture(scope="module")
def corpus(tmp_path_factory):
    """name → (path, what info, analyze and compare are to do: 2, or 0 with a prefix)."""
    root = tmp_path_factory.mktemp("bad-recordings")
    n = 400
    t = np.arange(n) * PERIOD
    q_ref = np.column_stack([np.sin(t), np.cos(t), np.full(n, 0.1)])
    good = write_mcap(
        root / "good.mcap",
        {"/controller/state": states(t, q_ref + 1e-3, q_ref, q_ref)},
        run_metadata(),
        chunk_size=4096,
    )
    data = good.read_bytes()
    chunks = _chunks(good)
    start, length = chunks[len(chunks) // 2]
    chunk = data[start : start + length]
    first_chunk = chunks[0][0]
    header_end = 8 + 9 + struct.unpack_from("<Q", data, 9)[0]
    flipped = bytearray(data)
    flipped[start + length - 40] ^= 0xFF
    records = zstandard.ZstdDecompressor().decompress(_records_of(chunk))
    files = {
        "empty": (b"", 2),
        "csv": (b"t,q5,q6,q7\n0,0,0,0\n", 2),
        "png": (b"\x89PNG\r\n\x1a\n" + bytes(64), 2),
        "header only": (data[:header_end], 2),
        "header claims 4 GiB": (data[:9] + struct.pack("<Q", FOUR_GIB) + data[17:], 2),
        "metadata only": (data[:first_chunk], "no cycles"),
        "cut inside a chunk": (data[: start + length // 2], 0),
        "corrupted chunk": (bytes(flipped), 0),
        "chunk record claims 4 GiB": (
            data[: start + 1] + struct.pack("<Q", FOUR_GIB) + data[start + 9 :],
            0,
        ),
        "chunk claims 4 GiB uncompressed": (
            data[:start]
            + _rebuilt_chunk(chunk, FOUR_GIB, _records_of(chunk))
            + data[start + length :],
            0,
        ),
        "zstd frame claims 512 MiB": (
            data[:start]
            + _rebuilt_chunk(chunk, 512 << 20, _zstd_claiming(512 << 20, records))
            + data[start + length :],
            0,
        ),
    }
    corpus = {
        name: (root / f"{name.replace(' ', '_')}.mcap", expected)
        for name, (content, expected) in files.items()
    }
    for (path, _), (content, _) in zip(corpus.values(), files.values(), strict=True):
        path.write_bytes(content)
    corpus["a directory"] = (root, 2)
    assert b"zstd" in chunk[:64] and len(chunks) > 4
    return good, corpus


def _command_lines(command: str, good: Path, paths: list[Path]) -> list[list[str]]:
    if command == "compare":
        return [["compare", str(good), str(path)] for path in paths]
    return [[command, str(path)] for path in paths]


@pytest.fixture(scope="module")
def outcomes(corpus):
    """command → corpus name → what it did, each command's corpus in one limited process."""
    good, files = corpus
    names, paths = list(files), [path for path, _ in files.values()]
    found = {}
    for command in ("info", "analyze", "compare"):
        result = subprocess.run(
            [
                sys.executable,
                "-c",
                LAUNCHER,
                json.dumps(_command_lines(command, good, paths)),
                str(HEADROOM),
            ],
            capture_output=True,
            text=True,
            timeout=120,
            stdin=subprocess.DEVNULL,
        )
        assert result.returncode == 0, result.stderr
        report = json.loads(result.stdout)
        assert report["limit_effective"], "the address-space limit did not hold"
        found[command] = dict(zip(names, report["results"], strict=True))
    return found


CASES = [
    (command, name)
    for command in ("info", "analyze", "compare")
    for name in (
        "empty",
        "csv",
        "png",
        "header only",
        "header claims 4 GiB",
        "metadata only",
        "cut inside a chunk",
        "corrupted chunk",
        "chunk record claims 4 GiB",
        "chunk claims 4 GiB uncompressed",
        "zstd frame claims 512 MiB",
        "a directory",
    )
]


@pytest.mark.parametrize(("command", "name"), CASES)
def test_a_bad_recording_is_one_line_and_exit_2_or_a_prefix_with_its_loss(
    corpus, outcomes, command, name
):
    path, expected = corpus[1][name]
    outcome = outcomes[command][name]
    assert "Traceback" not in outcome["out"] + outcome["err"], outcome["err"]
    if expected == "no cycles":  # what info lists is there, but not a cycle to analyse
        expected = 0 if command == "info" else 2
    if expected == 2:
        assert outcome["code"] == 2, outcome
        [line] = outcome["err"].splitlines()
        assert line.startswith(f"rcm-hil {command}: error: {path}"), line
        return
    assert outcome["code"] == 0, outcome
    said = outcome["out"]
    if command == "info":
        assert f"{path}: recovered prefix" in said and "loss:" in said, said
    else:
        assert "RECOVERED PREFIX" in said and "loss: " in said, said
        assert "RMS position error" in said or "rms_error.j5" in said, said


def test_a_cut_chunk_costs_its_own_cycles_only(corpus, outcomes):
    said = outcomes["analyze"]["cut inside a chunk"]["out"]
    assert "/controller/state:" in said and "what followed is not in the file" in said
