"""The project cites only what it ships: no unshipped spec, and every docs/ file it names exists."""

import re
from pathlib import Path

import afbdsc_nlink as A

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = Path(A.__file__).parent


def shipped_text():
    for path in [*PACKAGE.rglob("*.py"), ROOT / "README.md", *(ROOT / "docs").glob("*.md")]:
        yield path, path.read_text(encoding="utf-8")


def test_no_unshipped_spec_is_cited():
    cited = [str(p) for p, text in shipped_text() if re.search(r"\bSPEC\b", text)]
    assert not cited, cited


def test_every_docs_file_named_exists():
    named = {m for _, text in shipped_text() for m in re.findall(r"docs/([a-z_]+\.md)", text)}
    assert named, "the code cites docs/"
    missing = sorted(n for n in named if not (ROOT / "docs" / n).is_file())
    assert not missing, missing


def test_the_command_line_help_cites_no_spec(capsys):
    from afbdsc_nlink.cli.main import build_parser

    parser = build_parser()
    texts = [parser.format_help()]
    for action in parser._subparsers._group_actions:  # the sub-commands' own help
        texts += [sub.format_help() for sub in action.choices.values()]
    joined = "\n".join(texts)
    assert "SPEC" not in joined and "%%" not in joined
