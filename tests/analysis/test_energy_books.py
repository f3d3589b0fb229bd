"""The run-time energy book of a jump (pawjump.analysis.energy_books) on PAW-light-drive's optimized jump."""

import json

import pytest
from typer.testing import CliRunner

from pawjump.analysis.energy_books import GRAVITY_M_S2, jump_energy_book, preset_energy_book
from pawjump.cli import app
from pawjump.parameters import PRESETS
from pawjump.robot.spec import load_robot
from pawjump.runs.jump import Scenario, simulate

ROBOT = load_robot("paw-light-drive")


@pytest.fixture(scope="module")
def book():
    return jump_energy_book(simulate(PRESETS["optimized"], robot=ROBOT), ROBOT)


def test_battery_energy_is_spent_on_losses_and_rotor_work(book):
    """Between tau and takeoff the battery's energy = winding and amplifier losses + rotor work, up to the
    book's unbooked terms (back-emf constant mismatch, magnetic energy, PI sampling: a few per cent)."""
    spent = book["hip_copper_j"] + book["wheel_electrical_loss_j"] + book["hip_rotor_j"] + book["wheel_rotor_j"]
    assert book["battery_j"] == pytest.approx(spent, rel=0.05)


def test_transmissions_and_tyres_lose_energy(book):
    assert 0 < book["wheel_shaft_j"] < book["wheel_rotor_j"]
    assert 0 < book["hip_shaft_positive_j"] <= book["hip_rotor_j"]
    assert book["tyre_slip_j"] > 0 and book["tyre_slip_run_up_j"] > 0
    assert book["takeoff_kinetic_j"] < book["run_up_kinetic_j"]     # the run-up is spent on the jump


def test_apex_potential_is_m_g_dz(book):
    assert book["apex_potential_j"] == pytest.approx(book["mass_kg"] * GRAVITY_M_S2 * book["apex_cg_rise_m"])
    assert book["apex_cg_rise_m"] > 0


def test_no_takeoff_is_a_clear_error():
    grounded = simulate(PRESETS["optimized"], robot=load_robot("paw"), scenario=Scenario())
    with pytest.raises(ValueError, match="needs a result with its trace and a takeoff"):
        jump_energy_book(grounded, load_robot("paw"))


def test_the_preset_book_is_the_book_of_the_preset_jump(book):
    assert preset_energy_book("paw-light-drive", "optimized") == book


def test_analyze_energy_books_prints_the_book_rounded(book):
    out = CliRunner().invoke(app, ["analyze", "energy-books", "--robot", "paw-light-drive", "--preset", "optimized"])
    assert out.exit_code == 0, out.output
    assert json.loads(out.stdout) == {k: round(v, 4) for k, v in book.items()}


def test_analyze_energy_books_refuses_a_bad_set_in_one_line():
    out = CliRunner().invoke(app, ["analyze", "energy-books", "--set", "t_w"])
    assert out.exit_code == 2
    assert out.stderr.strip() == "error: --set 't_w': expected NAME=VALUE"
