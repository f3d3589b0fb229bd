"""The report of a small real study (paw-light-drive, which jumps): provenance, mm, the best jump's figures
and animation, and each surrogate's prediction beside the best trial's measured height."""

from __future__ import annotations

import re

import pytest
from typer.testing import CliRunner

from pawjump import __version__
from pawjump.cli import app
from pawjump.study.provenance import robot_sha256
from pawjump.robot.spec import load_robot
from pawjump.study.store import trials_dataframe

runner = CliRunner()
EVALUATIONS = 12


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    folder = tmp_path_factory.mktemp("report")
    url = f"sqlite:///{folder / 'small.db'}"
    r = runner.invoke(app, ["optimize", "--optimizer", "cmaes", "--population", "6", "--evaluations", str(EVALUATIONS),
                            "--robot", "paw-light-drive", "--storage", url, "--study", "small", "--workers", "0",
                            "--seed", "3", "--json"])
    assert r.exit_code == 0, r.output
    out = folder / "out"
    r = runner.invoke(app, ["report", "--storage", url, "--study", "small", "--out", str(out), "--params",
                            "omega2,t_w", "--folds", "3", "--sobol-n", "64", "--renderer", "matplotlib"])
    assert r.exit_code == 0, r.output
    page = (out / "index.html").read_text()
    return url, out, page, r.stdout


def _text(page: str) -> str:
    """The page without its embedded images, tags stripped."""
    page = re.sub(r"data:image/[a-z]+;base64,[A-Za-z0-9+/=]+", "", page)
    return re.sub(r"<[^>]+>", " ", page)


def test_provenance_block(report):
    url, _, page, _ = report
    text = " ".join(_text(page).split())
    section = text[text.index("Provenance"):text.index("Summary")]
    for field, value in (("pawjump version (report)", __version__), ("pawjump version (study)", __version__),
                         ("robot", "PAW-light-drive"),
                         ("robot spec SHA-256 (first 16 hex digits)", robot_sha256(load_robot("paw-light-drive"))),
                         ("optimizer", "cmaes"), ("seed", "3"), ("evaluations (trials stored)", str(EVALUATIONS)),
                         ("simulation step (ms)", "0.5"), ("study storage", url)):
        assert f"{field} {value}" in section
    assert re.search(r"report written \(UTC\) \d{4}-\d\d-\d\dT", section)
    assert re.search(r"study created \(UTC\) \d{4}-\d\d-\d\dT", section)


def test_mm_throughout_and_every_figure_and_table_captioned(report):
    _, _, page, _ = report
    assert not re.search(r"<th>[^<]*_m</th>", page)          # no column in metres
    assert not re.search(r"\((m|m/s)\)", _text(page))          # no axis or unit in metres
    figures = page.count("<figure>")
    assert figures >= 8 and page.count("<figcaption><b>Figure ") == figures
    assert page.count("<table") == page.count('<p class="caption"><b>Table ')


def test_best_jump_figures_and_animation_are_embedded(report):
    _, out, page, stdout = report
    assert "Side view of the jump" in page and "Hip angles, actual" in page
    assert page.count("data:image/gif;base64,") == 1 and (out / "best_jump.gif").read_bytes()[:3] == b"GIF"
    assert f"wrote {out / 'index.html'}: the report of study small" in stdout
    assert f"wrote {out / 'best_jump.gif'}: Figure" in stdout


def test_each_surrogate_prediction_beside_the_measured_best(report):
    url, _, page, _ = report
    best_mm = round(trials_dataframe(url, "small")["jump_height_m"].max() * 1000)
    said = re.findall(r"The (quadratic response surface|GP|additive spline) predicts (-?\d+) mm where the best "
                      r"trial jumped (\d+) mm", page)
    assert {name for name, *_ in said} == {"quadratic response surface", "GP", "additive spline"}
    assert all(int(measured) == best_mm for *_, measured in said)
    re_simulated = re.search(r"stored (\d+\.\d) mm, re-simulated (\d+\.\d) mm", page)
    assert re_simulated and re_simulated.group(1) == re_simulated.group(2)   # the recorded robot and step
