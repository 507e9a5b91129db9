"""Each SDO abort code and EMCY error code is written once, in its home module: the production
code's syntax trees hold their values nowhere else, however they are written (0x06020000,
100794368, 0x0602_0000, 0x0602 << 16, ...).

The values come from the homes themselves: every named SDO abort code (drivers.codec.sdo_abort:
32-bit values no other fact of the bench has) and every named EMCY code (drivers.codec.emcy_codes)
but the two round ones, 0x0000 "no error" (every zero) and 0x1000 "generic error" (4096 encoder
counts per revolution, statusword bit 12 = 1 << 12, object index 0x1000 device type). An EMCY
code is 16 bits and could mean something else elsewhere; none of the others does today (the
test says where if one comes: name it, or allow that file and value here saying what it is).
"""

import ast
import operator
from collections.abc import Iterator
from pathlib import Path

from drivers.codec import emcy_codes, sdo_abort

ROOT = Path(__file__).resolve().parents[1]
PRODUCTION = ("rcm_hil", "drivers", "plant_emulator", "benchmarks")
SDO_ABORT_HOME = "drivers/codec/sdo_abort.py"
EMCY_HOME = "drivers/codec/emcy_codes.py"
ROUND_EMCY_CODES = frozenset({emcy_codes.NO_ERROR, emcy_codes.GENERIC})

_BINARY = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.FloorDiv: operator.floordiv,
    ast.Mod: operator.mod,
    ast.LShift: operator.lshift,
    ast.RShift: operator.rshift,
    ast.BitOr: operator.or_,
    ast.BitAnd: operator.and_,
    ast.BitXor: operator.xor,
}
_UNARY = {ast.USub: operator.neg, ast.UAdd: operator.pos, ast.Invert: operator.invert}


def constant_int(node: ast.AST) -> int | None:
    """The value of an int literal or of a constant expression of them (unary and binary
    operators), None for anything else."""
    if isinstance(node, ast.Constant):
        value = node.value
        return value if isinstance(value, int) and not isinstance(value, bool) else None
    if isinstance(node, ast.UnaryOp) and type(node.op) in _UNARY:
        operand = constant_int(node.operand)
        return None if operand is None else _UNARY[type(node.op)](operand)
    if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
        left, right = constant_int(node.left), constant_int(node.right)
        if left is None or right is None:
            return None
        if isinstance(node.op, ast.LShift) and not 0 <= right <= 64:
            return None
        try:
            return _BINARY[type(node.op)](left, right)
        except (ZeroDivisionError, ValueError):
            return None
    return None


def constants_in(source: str) -> Iterator[tuple[int, int]]:
    """(line, value) of every constant int expression in `source`, nested ones included."""
    for node in ast.walk(ast.parse(source)):
        value = constant_int(node)
        if value is not None:
            yield node.lineno, value


def production_files() -> Iterator[tuple[str, str]]:
    for package in PRODUCTION:
        for path in sorted((ROOT / package).rglob("*.py")):
            yield path.relative_to(ROOT).as_posix(), path.read_text(encoding="utf-8")


def named_codes(module: object) -> set[int]:
    return {
        value
        for name, value in vars(module).items()
        if name.isupper() and isinstance(value, int) and not isinstance(value, bool)
    }


def stray_uses(codes: set[int], home: str) -> list[str]:
    found = []
    for path, source in production_files():
        if path == home:
            continue
        for line, value in constants_in(source):
            if value in codes:
                found.append(f"{path}:{line}: 0x{value:X}")
    return found


def test_the_finder_sees_a_value_however_it_is_written():
    snippet = (
        "a = 0x06020000\nb = 100794368\nc = 0x0602_0000\nd = 0x0602 << 16\n"
        "e = -(-0x06020000)\nf = (0x0602 << 16) | 0\ng = x | 0x06020000\n"
    )
    hits = [line for line, value in constants_in(snippet) if value == sdo_abort.NO_OBJECT]
    assert sorted(set(hits)) == [1, 2, 3, 4, 5, 6, 7]
    assert list(constants_in("h = True\ni = 'x'\nj = 1.5\n")) == []


def test_every_named_code_has_its_meaning_and_every_meaning_its_name():
    assert named_codes(sdo_abort) == set(sdo_abort.MEANINGS)
    assert named_codes(emcy_codes) == set(emcy_codes.MEANINGS)


def test_sdo_abort_codes_are_written_only_in_their_home():
    assert stray_uses(named_codes(sdo_abort), SDO_ABORT_HOME) == []


def test_emcy_codes_are_written_only_in_their_home():
    codes = named_codes(emcy_codes) - ROUND_EMCY_CODES
    assert stray_uses(codes, EMCY_HOME) == []
