"""The command line's figures: ``--format`` picks the file type, ``--dpi`` the resolution."""

import pytest
from matplotlib import image

from afbdsc_nlink.cli import main

SHORT = ["--robot", "two_link", "--duration", "1.1"]


def test_track_writes_its_figures_in_the_format_asked(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["track", *SHORT, "--out", str(out), "--format", "svg"]) == 0
    names = sorted(p.name for p in out.iterdir() if p.suffix in (".png", ".pdf", ".svg"))
    assert names == ["errors.svg", "tracking_afbdsc.svg"]
    assert (out / "errors.svg").read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_track_dpi_sets_the_pixel_size_of_a_png(tmp_path, capsys):
    widths = {}
    for dpi in (60, 120):
        out = tmp_path / f"run{dpi}"
        assert main(["track", *SHORT, "--out", str(out), "--dpi", str(dpi)]) == 0
        widths[dpi] = image.imread(out / "errors.png").shape[1]
    # the same figure at twice the resolution: twice the pixels, up to the rounding of one
    assert abs(widths[120] - 2 * widths[60]) <= 2


@pytest.mark.parametrize("dpi", ["0", "-5", "nan", "1e6"])
def test_a_dpi_outside_the_range_is_refused_naming_it(tmp_path, capsys, dpi):
    assert main(["track", *SHORT, "--out", str(tmp_path / "run"), f"--dpi={dpi}"]) != 0
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert "--dpi" in err and "[10, 2400]" in err
    assert not (tmp_path / "run").exists()


def test_a_format_matplotlib_cannot_name_is_refused_with_the_choices(tmp_path, capsys):
    assert main(["track", *SHORT, "--out", str(tmp_path / "run"), "--format", "jpg"]) == 2
    err = capsys.readouterr().err
    assert "png" in err and "pdf" in err and "svg" in err


@pytest.mark.parametrize("command", ["track", "sweep", "tune"])
def test_every_command_that_draws_takes_format_and_dpi(command, capsys):
    with pytest.raises(SystemExit):
        main([command, "--help"])
    text = capsys.readouterr().out
    assert "--format {png,pdf,svg}" in text and "--dpi DPI" in text
