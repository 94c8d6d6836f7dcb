"""The examples write to their output folder; into the tracked docs/figures/ only when asked."""

import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DRAWING_DOCS_FIGURES = ("robustness_panda", "anti_windup_panda", "realism", "tune_franka")


@pytest.fixture
def example(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "examples"))
    pytest.importorskip("pandas")
    return importlib.import_module


@pytest.mark.parametrize("name", DRAWING_DOCS_FIGURES)
def test_an_example_writes_to_afbdsc_out_examples_by_default(example, name):
    args = example(name).parse_args([])
    assert args.out == Path("afbdsc-out") / "examples" / name and not args.refresh_docs


@pytest.mark.parametrize("name", DRAWING_DOCS_FIGURES)
def test_an_example_draws_its_figures_into_out_unless_asked(example, name, tmp_path):
    figures_dir = example("_outputs").figures_dir
    args = example(name).parse_args(["--out", str(tmp_path / "run")])
    assert figures_dir(args) == tmp_path / "run" and (tmp_path / "run").is_dir()


@pytest.mark.parametrize("name", DRAWING_DOCS_FIGURES)
def test_refresh_docs_sends_the_figures_to_docs_figures_and_the_data_to_out(
    example, name, tmp_path
):
    figures_dir = example("_outputs").figures_dir
    args = example(name).parse_args(["--refresh-docs", "--out", str(tmp_path)])
    assert figures_dir(args) == ROOT / "docs" / "figures" and args.out == tmp_path
