"""The project cites only what it ships: no unshipped spec, and every docs/ file it names exists."""

import re
from pathlib import Path

import pytest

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


# --- the figures under docs/figures -------------------------------------------------------
FIGURES = ROOT / "docs" / "figures"
#: What each figure's title must name: its robot, and whether its torque was clipped.
TITLES = {
    "anti_windup_panda.png": ("panda", "200 plants", "torque clipped at ±[87×4, 12×3] N·m"),
    "certificate_fig4.png": ("Theorem 1", "two_link", "torque not clipped"),
    "compare_baselines_panda.png": ("panda", "32 plants", "slotine_li", "torque not clipped"),
    "compare_baselines_panda_clipped.png": ("panda", "32 plants", "torque clipped at"),
    "compare_baselines_xarm7_clipped.png": ("xarm7", "32 plants", "torque clipped at"),
    "realism_panda.png": ("panda", "nominal plant", "torque clipped at ±[87×4, 12×3] N·m"),
    "robustness_panda.png": ("panda", "200 plants", "torque not clipped"),
    "robustness_panda_clipped.png": ("panda", "200 plants", "torque clipped at"),
    "robustness_panda_distribution.png": ("panda", "200 plants", "torque not clipped"),
    "task_space_panda_square.png": ("panda", "payload 1 kg", "torque not clipped"),
    "task_space_ur5_circle.png": ("ur5", "payload 1 kg", "torque not clipped"),
    "tune_franka.png": ("panda", "48 held-out plants", "torque clipped at ±[87×4, 12×3] N·m"),
    "tune_franka_pruned.png": ("panda", "48 held-out plants", "pruned by the median rule"),
}


def _figures_named():
    """``docs/figures/<name>.png`` in the README and ``figures/<name>.png`` in docs/."""
    named = set(re.findall(r"docs/figures/([\w.-]+\.png)", (ROOT / "README.md").read_text()))
    for path in (ROOT / "docs").glob("*.md"):
        named |= set(re.findall(r"\(figures/([\w.-]+\.png)\)", path.read_text(encoding="utf-8")))
    return named


def test_every_figure_shown_exists_and_every_figure_is_shown_or_written_by_an_example():
    shown = _figures_named()
    written = {
        name
        for path in (ROOT / "examples").glob("*.py")
        for name in re.findall(r'"([\w-]+\.png)"', path.read_text(encoding="utf-8"))
    }
    present = {p.name for p in FIGURES.glob("*.png")}
    assert shown, "the docs show figures"
    assert sorted(shown - present) == [], "shown but missing"
    assert sorted(present - shown - written) == [], "in docs/figures but shown nowhere"


def test_every_figure_has_a_title_entry():
    assert {p.name for p in FIGURES.glob("*.png")} == set(TITLES)


@pytest.mark.parametrize("name", sorted(TITLES))
def test_a_figure_is_written_at_150_dpi_with_its_conditions_in_its_title(name):
    from PIL import Image

    with Image.open(FIGURES / name) as image:
        dpi, title, (width, height) = (
            image.info.get("dpi", (0, 0)),
            image.info.get("Title", ""),
            image.size,
        )
    assert round(dpi[0]) >= 150, dpi
    assert 1000 <= width <= 4000 and 600 <= height <= 4000, (width, height)
    for part in TITLES[name]:
        assert part in title, (part, title)


# The README's blocks: every ```python and ```bash block runs as written, in order, in one
# session (a fresh folder as the working directory), unless the line before its fence says
# `<!-- not run: why -->`. A ```bash block runs each line as the command line would.

FENCE = re.compile(
    r"(?:^<!-- not run: (?P<why>[^\n]*?) -->\n)?^```(?P<lang>python|bash)\n(?P<code>.*?)^```$",
    re.MULTILINE | re.DOTALL,
)


def readme_blocks():
    """(line, language, code, why it is not run or None) of each README block, in order."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for m in FENCE.finditer(text):
        line = text.count("\n", 0, m.start("code")) + 1
        yield line, m["lang"], m["code"], m["why"]


def run_shell_block(line, code):
    import shlex

    from afbdsc_nlink.cli import main

    for offset, command in enumerate(code.splitlines()):
        if not command.strip():
            continue
        argv = shlex.split(command)
        assert argv[0] == "afbdsc-nlink", f"README.md:{line + offset}: not a command of ours"
        assert main(argv[1:]) == 0, f"README.md:{line + offset}: {command}"


def test_the_readme_blocks_run_as_written(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    session = {"__name__": "__main__"}
    ran = 0
    for line, lang, code, why in readme_blocks():
        if why is not None:
            continue
        if lang == "python":
            exec(compile(code, f"README.md:{line}", "exec"), session)
        else:
            run_shell_block(line, code)
        ran += 1
    assert ran >= 6, "the short path's blocks run"


def test_a_readme_block_not_run_says_why():
    blocks = list(readme_blocks())
    assert blocks, "the README has code blocks"
    skipped = [(line, why) for line, _, _, why in blocks if why is not None]
    assert all(len(why.split()) >= 3 for _, why in skipped), skipped
    # The two commands are CI's contract: .ci/run runs them on a fresh clone, not this test.
    first_line, lang, code, why = blocks[0]
    assert lang == "bash" and why is not None and code.count("python3 -m venv") == 2
