"""The project's docs against the project: every place in the code that docs/architecture.md
names exists, every link of the README and of docs/*.md stays inside the repository, and the
code cites the project's docs, never an issue or a document outside the repository.

Syntax (docs/architecture.md, "References"): a backticked ``path/to/file.py:Name`` or
``path/to/file.py:Class.method``, the path from the repository's root; a backticked path alone
that ends in ``.py`` or ``/`` names a file or folder. Links are Markdown links ``[text](target)``
(relative to the file that holds them) and backticked paths of Markdown files ``docs/x.md``
(relative to the root, as the README names files); neither may leave the repository.
"""

import ast
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ARCHITECTURE = ROOT / "docs" / "architecture.md"
DOCS = (ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")))

_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
REFERENCE = re.compile(rf"`([A-Za-z0-9_./-]+\.py):({_NAME}(?:\.{_NAME})*)`")
PLAIN_PATH = re.compile(r"`([A-Za-z0-9_.-]+(?:/[A-Za-z0-9_.-]+)*(?:\.py|/))`")
MARKDOWN_LINK = re.compile(r"\[[^\]\n]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
MD_PATH = re.compile(r"(\S+\.md)(?:#\S*)?")  # a document, maybe with an anchor
# An inline code span (it may wrap over lines), outside fenced code blocks.
BACKTICKED = re.compile(r"(?<!`)`([^`]+)`(?!`)")
FENCED = re.compile(r"^```.*?^```", re.DOTALL | re.MULTILINE)
_URL = re.compile(r"^[A-Za-z][A-Za-z0-9+.-]*:")  # http:, https:, mailto: …

# What a newcomer asks first, each answered by a row of the page's "Where each behaviour lives".
REQUIRED_ROWS = (
    "where the SYNC is sent",
    "where the statusword is decoded",
    "where friction is computed",
    "where N·m becomes ‰",
    "where a protective stop starts",
    "where MCAP channels are named",
)


def code_spans(text: str) -> list[str]:
    """The inline code spans of Markdown ``text``, whitespace runs made one space."""
    return [" ".join(span.split()) for span in BACKTICKED.findall(FENCED.sub("", text))]


def _defined(body: list[ast.stmt]) -> dict[str, ast.AST]:
    """Names a module or class body defines: functions, classes, assigned names."""
    names: dict[str, ast.AST] = {}
    for node in body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names[node.name] = node
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    names[target.id] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
    return names


def _problem(path: str, qualname: str) -> str | None:
    """Why ``path:qualname`` names nothing, or None when it names a definition."""
    file = ROOT / path
    if not file.is_file():
        return f"{path}: no such file"
    scope = ast.parse(file.read_text(encoding="utf-8"), filename=path)
    body = scope.body
    done: list[str] = []
    for part in qualname.split("."):
        node = _defined(body).get(part)
        if node is None:
            where = ".".join(done) or "the module"
            return f"{path}:{qualname}: {where} defines no {part!r}"
        done.append(part)
        body = getattr(node, "body", [])
    return None


def references() -> list[tuple[str, str]]:
    return REFERENCE.findall(ARCHITECTURE.read_text(encoding="utf-8"))


def test_the_architecture_names_enough_places_for_the_check_to_mean_something():
    assert len(references()) >= 40, "the reference syntax of docs/architecture.md changed?"


def test_every_backticked_code_place_is_written_in_the_reference_syntax():
    """A `file.py:...` the syntax does not take (``f.py:g()``, ``f.py::g``) would go unchecked."""
    spans = code_spans(ARCHITECTURE.read_text(encoding="utf-8"))
    odd = [s for s in spans if ".py:" in s and not REFERENCE.fullmatch(f"`{s}`")]
    assert not odd, f"not in the form path/to/file.py:Name or :Class.method: {odd}"


def test_every_place_the_architecture_names_exists():
    problems = [p for path, name in references() if (p := _problem(path, name)) is not None]
    assert not problems, "docs/architecture.md names what is not there:\n" + "\n".join(problems)


def test_every_path_the_architecture_names_exists():
    text = ARCHITECTURE.read_text(encoding="utf-8")
    missing = sorted({p for p in PLAIN_PATH.findall(text) if not (ROOT / p).exists()})
    assert not missing, f"docs/architecture.md names paths that do not exist: {missing}"


def test_the_architecture_answers_where_each_asked_behaviour_lives():
    rows = [
        line
        for line in ARCHITECTURE.read_text(encoding="utf-8").splitlines()
        if line.startswith("| where ")
    ]
    for question in REQUIRED_ROWS:
        answers = [row for row in rows if row.startswith(f"| {question}")]
        assert answers, f"docs/architecture.md has no row '{question}'"
        assert REFERENCE.search(answers[0]), f"the row '{question}' names no file:function"


def _inside(target: Path) -> bool:
    return target.resolve().is_relative_to(ROOT)


def _link_problems(doc: Path) -> list[str]:
    text = doc.read_text(encoding="utf-8")
    name = doc.relative_to(ROOT)
    problems = []
    for target in MARKDOWN_LINK.findall(text):
        if _URL.match(target) or target.startswith("#"):
            continue
        path = target.split("#", 1)[0]
        resolved = doc.parent / path
        if path.startswith("/") or not _inside(resolved):
            problems.append(f"{name}: link {target!r} leaves the repository")
        elif not resolved.exists():
            problems.append(f"{name}: link {target!r} resolves to nothing")
    for span in code_spans(text):
        document = MD_PATH.fullmatch(span)
        if span.startswith("../") or "/../" in span:
            problems.append(f"{name}: `{span}` leaves the repository")
        elif document is not None:
            path = document.group(1)
            if path.startswith("/") or not _inside(ROOT / path):
                problems.append(f"{name}: `{span}` leaves the repository")
            elif not (ROOT / path).is_file():
                problems.append(f"{name}: `{span}` is no file of the repository")
    return problems


@pytest.mark.parametrize("doc", DOCS, ids=lambda d: str(d.relative_to(ROOT)))
def test_links_stay_inside_the_repository_and_resolve(doc):
    problems = _link_problems(doc)
    assert not problems, "\n".join(problems)


def test_a_link_out_of_the_repository_is_caught(tmp_path, monkeypatch):
    """The check itself: the README's old design line and a link up out of the tree fail."""
    tmp_path = tmp_path.resolve()
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "here.md").write_text("x")
    doc = tmp_path / "README.md"
    doc.write_text(
        "Design: `../shared/DESIGN.md`; [up](../x.md); [ok](docs/here.md); "
        "`docs/here.md`; `docs/gone.md`; [web](https://example.org/a.md)\n"
    )
    problems = _link_problems(doc)
    assert problems == [
        "README.md: link '../x.md' leaves the repository",
        "README.md: `../shared/DESIGN.md` leaves the repository",
        "README.md: `docs/gone.md` is no file of the repository",
    ]


def test_a_missing_method_is_caught():
    assert _problem("drivers/master/network.py", "DriveNetwork.cycle") is None
    assert "defines no 'no_such_method'" in _problem(
        "drivers/master/network.py", "DriveNetwork.no_such_method"
    )
    assert "no such file" in _problem("drivers/master/no_such_file.py", "x")


# What the code's docstrings and comments may not cite: an issue (its text is not in the
# repository and does not say how the code is now) or a document outside the repository.
OUTSIDE_CITATION = re.compile(r"\b[Ii]ssues? #?\d+|\bDESIGN §|(?<![\w/])reference/|\.\./shared/")


def test_the_code_cites_the_projects_docs_never_an_issue_or_a_file_outside_it():
    this = Path(__file__).resolve()
    found = [
        f"{path.relative_to(ROOT)}:{number}: {line.strip()}"
        for folder in (
            "rcm_hil",
            "drivers",
            "plant_emulator",
            "bench_common",
            "benchmarks",
            "tests",
        )
        for path in sorted((ROOT / folder).rglob("*.py"))
        if path != this
        for number, line in enumerate(path.read_text().splitlines(), 1)
        if OUTSIDE_CITATION.search(line)
    ]
    assert not found, "cites what is not in the repository:\n" + "\n".join(found)


def test_an_issue_or_a_design_section_outside_the_repository_is_caught():
    for line in ("(issue 7)", "Issue 12: x", "(DESIGN §3)", "reference/cia402.md", "../shared/x"):
        assert OUTSIDE_CITATION.search(line), line
    for line in ("docs/architecture.md §3", "docs/faults.md", "a tissue 3", "the issue is"):
        assert not OUTSIDE_CITATION.search(line), line
