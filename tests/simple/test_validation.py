"""Validation against the full model (section 4.3), written against docs/CONTRACTS.md."""

import math
from dataclasses import dataclass, field

import pytest

from pawjump.robot.spec import load_robot
from pawjump.simple import TABLE_4_2, TABLE_4_3, solve_stance
from pawjump.simple.validation import (
    simple_params_from_robot,
    validate_against_full_model,
    validation_table_markdown,
)


@dataclass(frozen=True)
class FakeStandingJump:
    takeoff_velocity_m_s: float = 1.4
    takeoff_angle_rad: float = 0.7
    front_liftoff_state: dict = field(default_factory=lambda: dict(TABLE_4_3.as_dict()))


def test_validation_uses_the_front_liftoff_state_as_initial_conditions():
    calls = []

    def standing_jump(*, robot=None):
        calls.append(robot)
        return FakeStandingJump()

    result = validate_against_full_model(params=TABLE_4_2, robot="paw", standing_jump=standing_jump)
    assert calls == ["paw"]
    assert result.initial == TABLE_4_3
    assert result.simple.takeoff_velocity_m_s == solve_stance().takeoff_velocity_m_s
    assert result.velocity_difference_m_s == pytest.approx(result.simple.takeoff_velocity_m_s - 1.4)
    assert result.angle_difference_rad == pytest.approx(result.simple.takeoff_angle_rad - 0.7)
    table = validation_table_markdown(result)
    assert "| full (MuJoCo standing jump) | - | 1.400 | 0.700 | - |" in table
    assert f"{result.simple.takeoff_velocity_m_s:.3f}" in table
    assert "theta0 = 1.22" in table


def test_bundled_robot_gives_table_4_2():
    assert simple_params_from_robot(load_robot()) == TABLE_4_2


def test_validation_rejects_an_incomplete_liftoff_state():
    state = TABLE_4_3.as_dict()
    del state["d0dot"]
    with pytest.raises(ValueError, match="missing initial condition"):
        validate_against_full_model(standing_jump=lambda robot=None: FakeStandingJump(front_liftoff_state=state))


def test_validation_against_the_full_model():
    result = validate_against_full_model()
    assert result.simple.took_off
    assert result.full_takeoff_velocity_m_s > 0.3      # the full model's standing jump really jumps
    # The simple model drives the hip at a constant rate with unlimited torque and massless legs; the full
    # model's hip is current- and back-emf-limited (about 8 rad/s at the leg). So the simple model must be
    # at least as fast. The measured gap (about 55 %, docs/simple_model.md) is larger than the thesis's
    # "fairly good" agreement; it is reported there, not hidden here.
    assert result.simple.takeoff_velocity_m_s >= result.full_takeoff_velocity_m_s
    assert math.isfinite(result.angle_difference_rad)
