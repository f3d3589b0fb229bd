"""The one output contract of ``--json`` (issue 22 item 7): every command that takes ``--json`` prints one
compact JSON object on one line of stdout, with every key of its schema present (null where a run has no
value), and its human text (warnings, ``wrote PATH`` lines, progress) on stderr.

:data:`SCHEMAS` is the schema of each command: key -> (JSON type, unit, meaning). :func:`emit` prints a
payload under it; :func:`markdown` renders docs/cli-json.md from it (``python -m pawjump.cli.contract``
writes the page; tests/cli/test_json_contract.py checks the page, and each command's output, against it).
"""

from __future__ import annotations

import json
import sys
from typing import Any, Mapping

# JSON types: number, integer, string, boolean, object, array; "|null" where a run may have no value.
NUM, NUM_NULL, INT, INT_NULL, STR, STR_NULL = "number", "number|null", "integer", "integer|null", "string", "string|null"
BOOL, BOOL_NULL, OBJ, OBJ_NULL, ARR, ARR_NULL = "boolean", "boolean|null", "object", "object|null", "array", "array|null"

Field = tuple[str, str, str]   # (JSON type, unit, meaning)

_SUFFIX_UNITS = (("_rad_s", "rad/s"), ("_m_s", "m/s"), ("_kg_m2", "kg m^2"), ("_nm_rad", "N m/rad"),
                 ("_nm_s_rad", "N m s/rad"), ("_nm", "N m"), ("_kg", "kg"), ("_rad", "rad"), ("_m", "m"),
                 ("_s", "s"), ("_n", "N"), ("_j", "J"), ("_v", "V"), ("_a", "A"), ("_hz", "Hz"))


def unit_of(key: str) -> str:
    """The SI unit a key's name ends in (``takeoff_velocity_m_s`` -> ``m/s``); "" when it names none."""
    return next((unit for suffix, unit in _SUFFIX_UNITS if key.endswith(suffix)), "")


def _fields(spec: Mapping[str, tuple[str, ...]]) -> dict[str, Field]:
    """(type, meaning) per key, the unit read from the key's name; (type, meaning, unit) where the name
    ends like a unit but is none (``sobol_n``)."""
    return {key: (entry[0], entry[2] if len(entry) > 2 else unit_of(key), entry[1]) for key, entry in spec.items()}


_FILES = {"figures": (ARR_NULL, "paths of the figures written (--plot); null without --plot")}

_JUMP_METRICS = {
    "jump_height_m": (NUM, "obstacle height the jump clears (thesis section 5.2, tyre convention); 0 when failed"),
    "jump_height_hub_m": (NUM, "the same crossing on the wheel centres' paths (hub convention)"),
    "step_clearance_m": (NUM, "highest step the wheel paths clear (tyre convention)"),
    "step_clearance_hub_m": (NUM, "the same on the wheel centres' paths"),
    "takeoff_time_s": (NUM_NULL, "rear wheels leave the ground; null: no takeoff"),
    "takeoff_velocity_m_s": (NUM_NULL, "CG speed at takeoff"),
    "takeoff_angle_rad": (NUM_NULL, "CG velocity angle at takeoff"),
    "landing_time_s": (NUM_NULL, "first wheel back on the ground"),
    "flight_time_s": (NUM_NULL, "landing minus takeoff"),
    "max_rear_leg_compression_m": (NUM, "largest rear spring compression"),
    "max_front_leg_compression_m": (NUM, "largest front spring compression"),
    "max_rear_wheel_speed_rad_s": (NUM, "signed extreme of the rear wheel speed (largest)"),
    "min_rear_wheel_speed_rad_s": (NUM, "signed extreme of the rear wheel speed (smallest)"),
    "peak_hip_torque_nm": (NUM, "largest hip torque"),
    "peak_hip_current_a": (NUM, "largest hip motor current"),
    "peak_wheel_current_a": (NUM, "largest wheel motor current"),
    "min_battery_voltage_v": (NUM, "lowest battery voltage under load"),
    "energy_drawn_j": (NUM, "battery energy drawn"),
    "max_body_pitch_rad": (NUM, "largest body pitch"),
    "min_body_pitch_rad": (NUM, "smallest body pitch"),
    "rear_contact_chatter_fraction": (NUM_NULL, "fraction of the thrust window the rear contact chatters (-)"),
    "tipped_back": (BOOL, "the body tipped over backwards"),
    "tip_back_time_s": (NUM_NULL, "when it tipped back; null: it did not"),
    "front_lift_longest_s": (NUM, "longest front-wheel lift before the thrust"),
    "front_clearance_max_m": (NUM, "highest front-wheel lift"),
    "front_wheels_lift_before_thrust": (BOOL, "the front wheels left the ground before the rear thrust"),
    "jump_end_time_s": (NUM, "end of the window the jump is measured in"),
    "simulated_time_s": (NUM, "simulated time"),
    "failed": (BOOL, "the jump failed (tipped, diverged, never took off, ...)"),
    "failure_reason": (STR_NULL, "why it failed; null when it did not"),
    "note": (STR_NULL, "a remark on the result (e.g. the thesis's figure for this preset); null when none"),
    "zero_height_reason": (STR_NULL, "why jump_height_m is 0; null when it is above 0"),
    "crossing_x_m": (NUM_NULL, "forward position of the wheel paths' crossing; null: no crossing"),
    "stop_reason": (STR_NULL, "why the run ended before its cap; null for a scene run"),
    "scene": (STR, "open, box, stairs or drop"),
    "obstacle_cleared": (BOOL_NULL, "the step was cleared; null without a step"),
    "landed_on_step": (BOOL_NULL, "the robot ended on the step's top; null without a step"),
    "final_speed_m_s": (NUM, "forward speed at the end"),
    "max_landing_impact_n": (NUM_NULL, "largest wheel force on landing; null: no landing"),
    "upright_at_end": (BOOL, "the body is upright at the end"),
    "wheel_off_face_contact_s": (NUM, "time a wheel touched a step's face"),
    "obstacle_height_m": (NUM_NULL, "the step's height (--obstacle-height); null without one"),
    "obstacle_distance_m": (NUM_NULL, "its near edge ahead of the start; null without one"),
    "rolling_s": (NUM_NULL, "rolling at omega1 before the jump (timed to the step); null: untimed"),
    "steps_climbed": (INT_NULL, "stairs climbed; null for a run without stairs"),
    "behaviour": (STR_NULL, "the behaviour run (behaviour presets, --behaviour); null for the thesis jump"),
    "behaviour_params": (OBJ_NULL, "the behaviour's own parameters; null for the thesis jump"),
    "start_speed_m_s": (NUM_NULL, "rolling start speed; null for the thesis jump"),
    "allow_body_contact": (STR_NULL, "none or rear; null for the thesis jump"),
    "approach_s": (NUM_NULL, "rolling at the start speed before the behaviour; null for the thesis jump"),
    "body_contact_s": (NUM_NULL, "time the body touched the scene; null for the thesis jump"),
}

SCHEMAS: dict[str, dict[str, Field]] = {
    "simulate": _fields({
        **_JUMP_METRICS,
        "params": (OBJ_NULL, "the eight jump parameters simulated (registry units: rad, rad/s, s)"),
        "preset": (STR, "the preset (pawjump.PRESETS)"),
        "robot": (STR, "the robot's name"),
        "height_reference": (STR, "tyre or hub: the height convention the table headlines"),
        "trace": (STR_NULL, "the trace file written (--trace); null without --trace"),
        **_FILES,
    }),
    "standup": _fields({
        "final_hip_height_m": (NUM, "hip height at the end"),
        "max_hip_torque_nm": (NUM, "largest hip torque"),
        "max_hip_tracking_error_rad": (NUM, "largest hip angle error"),
        "failed": (BOOL, "the robot did not stand up"),
        "failure_reason": (STR_NULL, "why; null when it stood up"),
        **_FILES,
    }),
    "standing-jump": _fields({
        "takeoff_time_s": (NUM_NULL, "rear wheels leave the ground; null: no takeoff"),
        "takeoff_velocity_m_s": (NUM_NULL, "CG speed at takeoff"),
        "takeoff_angle_rad": (NUM_NULL, "CG velocity angle at takeoff"),
        "front_liftoff_time_s": (NUM_NULL, "front wheels leave the ground"),
        "front_liftoff_state": (OBJ_NULL, "the simple model's initial conditions at the front liftoff"),
        "failed": (BOOL, "the jump failed"),
        "failure_reason": (STR_NULL, "why; null when it did not"),
    }),
    "optimize": _fields({
        "objective": (STR, "the optimized metric (jump_height_m, step_clearance_m, ...)"),
        "best_height_m": (NUM, "best value of the objective"),
        "best_params": (OBJ_NULL, "its parameters (design variables included with --design)"),
        "best_jump_height_m": (NUM, "best crossing height evaluated, whatever is optimized"),
        "best_jump_params": (OBJ_NULL, "its parameters"),
        "active_bounds": (OBJ, "parameter -> lower|upper: the best within 1 % of the range of a bound"),
        "evaluations": (INT, "evaluations in the study"),
        "new_evaluations": (INT, "evaluated by this run"),
        "resumed_evaluations": (INT, "taken from the store (--resume)"),
        "generations": (INT, "generations told to the optimizer"),
        "wall_time_s": (NUM, "wall time of the run"),
        "stop_reasons": (OBJ, "rule -> value that stopped the run"),
        "optimizer": (STR, "the optimizer's name"),
        "study": (STR, "the study's name"),
        "storage": (STR, "the store's URL, password masked"),
        "height_reference": (STR, "tyre or hub"),
        "warnings": (ARR, "sentences about the result (every evaluation scored the same, ...)"),
        "best_design": (OBJ_NULL, "the best design's variables (--design); null for a jump run"),
        "base_robot": (STR_NULL, "the robot the design varies; null for a jump run"),
        "design_names": (ARR_NULL, "the design variables searched; null for a jump run"),
        "fixed": (OBJ_NULL, "variables held fixed (LOWER = UPPER); null for a jump run"),
        "tipback_penalty": (NUM_NULL, "--tipback-factor under --penalize-tipback; null otherwise"),
        "plot": (ARR_NULL, "the convergence files written (--plot); null without --plot"),
    }),
    "sensitivity": _fields({
        "base": (OBJ, "the base's eight jump parameters"),
        "base_jump_height_m": (NUM, "the base jump's height"),
        "sweeps": (OBJ, "parameter -> [{value, jump_height_m, failed, failure_mode, failure_reason}]"),
        "preset": (STR, "the base preset"),
        "robot": (STR, "the robot's name"),
        **_FILES,
    }),
    "simple": _fields({
        "takeoff_time_s": (NUM_NULL, "takeoff; null: none in --t-max"),
        "takeoff_velocity_m_s": (NUM_NULL, "CG speed at takeoff"),
        "takeoff_angle_rad": (NUM_NULL, "CG velocity angle at takeoff"),
        "takeoff_event": (STR_NULL, "what ended the stance"),
        "took_off": (BOOL, "the stance ended in a takeoff"),
        "upward": (BOOL, "the takeoff velocity points up"),
        "end_time_s": (NUM, "end of the solve"),
        "min_normal_force_n": (NUM, "smallest ground force"),
        "peak_friction_ratio": (NUM, "largest friction over normal force (-)"),
        "peak_hip_torque_nm": (NUM, "largest hip torque"),
        "hip_work_j": (NUM, "hip work"),
        "energy_balance_error_j": (NUM, "energy balance residual"),
        "end_state": (OBJ, "the state at the end (SI, names with units)"),
        "params": (OBJ, "the model inputs"),
        "initial": (OBJ, "the initial conditions"),
        "n_steps": (INT, "solver steps"),
        "pi_groups": (OBJ, "the dimensionless groups of Table 4.7 (-)"),
    }),
    "robot": _fields({
        "robot": (STR, "the robot's name"),
        "file": (STR, "the TOML file read, or 'bundled paw.toml'"),
        "values": (OBJ, "field -> {value, unit, range, source}"),
        "derived": (OBJ, "derived quantity -> value (its unit and meaning in derived_info)"),
        "derived_info": (OBJ, "derived quantity -> {unit, low, high, description}"),
    }),
    "identify-belt": _fields({
        "k_belt_nm_rad": (NUM, "belt stiffness, mean of the hips"),
        "zeta": (NUM, "damping ratio (-)"),
        "c_belt_nm_s_rad": (NUM, "belt damping"),
        "i_belt_kg_m2": (NUM, "inertia at the leg used by the fit"),
        "a1_rad": (NUM, "first ring-down peak"),
        "a2_rad": (NUM, "second ring-down peak"),
        "period_s": (NUM, "ring-down period"),
        "switch_off_s": (NUM, "when the motors were switched off"),
        "stretch_r2": (NUM, "R^2 of the stretch line (-)"),
        "i_belt_from_period_kg_m2": (NUM, "inertia the period implies"),
        "source": (STR, "simulation or the --trace file"),
        "hips": (ARR, "per hip: {hip, k_belt_nm_rad, zeta, ...}"),
        "robot": (OBJ_NULL, "the robot's declared belt {k_belt_nm_rad, c_belt_nm_s_rad, zeta}; null for --trace"),
        "threshold_nm": (NUM_NULL, "switch-off torque of the simulated test; null for --trace"),
        "clamped_leg_motion_rad": (NUM_NULL, "leg motion while clamped; null for --trace"),
        **_FILES,
    }),
    "robustness": _fields({
        "samples": (INT, "perturbed robots"),
        "seed": (INT, "random seed"),
        "perturb": (NUM, "relative perturbation (-)"),
        "perturbed_fields": (ARR, "robot fields perturbed"),
        "battery_range_v": (ARR, "[low, high] battery voltages drawn, V"),
        "jump_height_m": (OBJ, "{mean, std, min, max, spread} of the crossing height, m"),
        "step_clearance_m": (OBJ, "{mean, std, min, max, spread} of the step clearance, m"),
        "failures": (INT, "failed samples"),
        "failure_reasons": (OBJ, "reason -> count"),
        "per_sample": (ARR, "[{battery_v, jump_height_m, step_clearance_m}]"),
        "preset": (STR, "the preset"),
        "params": (OBJ, "its eight jump parameters"),
        "robot": (STR, "the robot's name"),
    }),
    "calibrate": _fields({
        "targets": (ARR, "[{name, target, achieved, unit, achieved_perturbed_mean}]"),
        "loss": (NUM, "best candidate's loss over the perturbed copies (-)"),
        "nominal_loss": (NUM, "its loss at the nominal values (-)"),
        "evaluations": (INT, "candidates in the study"),
        "new_evaluations": (INT, "evaluated by this run"),
        "replayed_evaluations": (INT, "taken from the store"),
        "at_bounds": (ARR, "fields within 2 % of a bound"),
        "at_bound_sides": (OBJ, "field -> lower|upper"),
        "robot_file": (STR, "the calibrated robot TOML written"),
        "targets_file": (STR_NULL, "the targets file; null for the built-in targets"),
        "values": (OBJ, "calibrated values"),
        "start_values": (OBJ, "values at the start"),
        "held": (OBJ, "values held fixed"),
        "ranges": (OBJ, "field -> [lower, upper] searched"),
        "log_scaled": (ARR, "fields searched on a log scale"),
        "storage": (STR, "the store's URL"),
        "study": (STR, "the study's name"),
        "seed": (INT, "random seed"),
        "engine": (STR, "mujoco or drake"),
        "start_loss": (NUM_NULL, "loss of the robot as given; null when not evaluated"),
        "wall_time_s": (NUM, "wall time"),
        "notes": (ARR, "remarks on the calibration"),
    }),
    "animate": _fields({
        "file": (STR, "the animation written (.gif or .mp4)"),
        "renderer": (STR, "mujoco (offscreen GL) or matplotlib"),
        "fps": (INT, "frames per second of simulated time", "1/s"),
        "preset": (STR, "the preset"),
        "robot": (STR, "the robot's name"),
    }),
    "export-mjcf": _fields({
        "robot": (STR, "the robot's name"),
        "folder": (STR, "the folder written"),
        "files": (ARR, "the files written (paw.xml, scene.xml, README.md)"),
    }),
    "export-trials": _fields({
        "file": (STR, "the table written (.csv or .parquet, with the study's provenance)"),
        "study": (STR, "the study's name"),
        "trials": (INT, "rows (one per trial)"),
        "robot": (STR_NULL, "the robot the study recorded; null when it recorded none"),
        "columns": (ARR, "the table's columns"),
    }),
    "pi-sweep": _fields({
        "runs": (INT, "simple-model runs"),
        "took_off": (INT, "runs that took off"),
        "upward": (INT, "runs whose takeoff velocity points up"),
        "events": (OBJ, "takeoff event -> runs"),
        "wall_time_s": (NUM, "wall time"),
        "runs_file": (STR, "the runs table written"),
        "figures": (ARR, "Figures 4.3-4.6 written (empty with --no-figures)"),
    }),
    "report": _fields({
        "index": (STR, "the report's index.html"),
        "study": (STR, "the study's name"),
        "sections": (ARR, "the page's sections"),
        "notes": (ARR, "sections that could not be built, and why"),
        "files": (ARR, "index.html and the files beside it (tables, the animation)"),
    }),
    "analyze rsm": _fields({
        "response": (STR, "the trial column fitted (jump_height_m or step_clearance_m)"),
        "r2": (NUM_NULL, "R^2 in sample (-)"),
        "r2_adj": (NUM_NULL, "adjusted R^2 (-)"),
        "r2_cv": (NUM_NULL, "cross-validated R^2 (-)"),
        "cv_method": (STR, "k-fold or leave-one-out"),
        "n": (INT, "successful trials fitted"),
        "residual_dof": (INT, "residual degrees of freedom"),
        "centers": (OBJ, "parameter -> centre the terms are centred on"),
        "terms": (ARR, "[{term, coef, std_err, t, p}]: coefficients in m of height"),
        "warnings": (ARR, "e.g. a cross-validated R^2 under 0.3: the t ratios are not evidence"),
        **_FILES,
    }),
    "analyze surrogate": _fields({
        "response": (STR, "the trial column fitted"),
        "n": (INT, "successful trials"),
        "folds": (INT, "cross-validation folds"),
        "models": (ARR, "[{name, r2_cv}]"),
        "best": (STR, "the surrogate with the best r2_cv"),
        "skipped": (OBJ, "model -> why it was skipped"),
        "sobol": (OBJ, "parameter -> {S1, S1_conf, ST, ST_conf} (-)"),
        "sobol_n": (INT, "Sobol base sample N", ""),
        "sobol_bounds": (OBJ, "parameter -> [lower, upper] sampled"),
        "ranking": (ARR, "[{parameter, S1, ST, max_abs_t, t_rank, ST_rank, ...}]"),
        "warnings": (ARR, "sentences about the fit"),
        **_FILES,
    }),
    "step-search": _fields({
        "score": (NUM, "the best candidate's score (the mean over the distances)"),
        "values": (OBJ, "the best candidate's behaviour and jump parameters searched, by name"),
        "command": (STR, "the `pawjump simulate` line that re-runs the best candidate"),
        "step_clearance_m": (NUM_NULL, "its step clearance, m"),
        "obstacle_cleared": (BOOL_NULL, "whether it cleared the box"),
        "landed_on_step": (BOOL_NULL, "whether it landed on the box's top"),
        "steps_climbed": (INT_NULL, "stairs: steps climbed"),
        "final_speed_m_s": (NUM_NULL, "forward speed at the end of the run, m/s"),
        "max_landing_impact_n": (NUM_NULL, "largest wheel normal force after the landing, N"),
        "wheel_off_face_contact_s": (NUM_NULL, "time the wheels touched a face or an edge, s"),
        "failure_reason": (STR_NULL, "why the best candidate failed, or null"),
        "scores_by_distance": (OBJ_NULL, "the score at each distance (several --distance values)"),
    }),
    "analyze energy-books": _fields({
        "mass_kg": (NUM, "the robot's total mass"),
        "run_up_speed_m_s": (NUM, "forward speed at the end of the run-up"),
        "run_up_kinetic_j": (NUM, "kinetic energy at the end of the run-up"),
        "takeoff_vx_m_s": (NUM, "CG forward speed at takeoff"),
        "takeoff_vz_m_s": (NUM, "CG vertical speed at takeoff"),
        "takeoff_kinetic_j": (NUM, "translational kinetic energy at takeoff"),
        "takeoff_pitch_rate_rad_s": (NUM, "body pitch rate at takeoff"),
        "takeoff_rotation_j": (NUM, "rotational kinetic energy at takeoff"),
        "apex_cg_rise_m": (NUM, "CG rise from takeoff to the apex"),
        "apex_potential_j": (NUM, "potential energy of that rise"),
        "hip_rotor_j": (NUM, "energy through the hip rotors"),
        "hip_shaft_j": (NUM, "net work of the hip shafts"),
        "hip_shaft_positive_j": (NUM, "positive work of the hip shafts"),
        "hip_copper_j": (NUM, "hip motor copper loss"),
        "wheel_rotor_j": (NUM, "energy through the wheel rotors"),
        "wheel_shaft_j": (NUM, "net work of the wheel shafts"),
        "wheel_electrical_loss_j": (NUM, "wheel motor electrical loss"),
        "tyre_slip_j": (NUM, "energy lost to tyre slip"),
        "tyre_slip_run_up_j": (NUM, "of it, during the run-up"),
        "battery_j": (NUM, "battery energy drawn"),
        "battery_run_up_j": (NUM, "of it, during the run-up"),
        "spring_peak_rear_j": (NUM, "peak energy in the rear springs"),
        "spring_peak_front_j": (NUM, "peak energy in the front springs"),
        "hip_peak_current_a": (NUM, "largest hip motor current"),
        "hip_voltage_saturated_share": (NUM, "share of the thrust the hip drive is voltage-saturated (-)"),
    }),
    "analyze battery": _fields({
        "params": (OBJ, "the eight jump parameters"),
        "preset": (STR, "the preset"),
        "robot": (STR, "the robot's name"),
        "points": (ARR, "[{battery_voltage_v, jump_height_m, failed, failure_reason}]"),
        **_FILES,
    }),
}


# Commands whose output is JSON without a --json option (`step-search` also writes one JSON line per
# generation to stderr as it runs, its progress).
JSON_ONLY = ("analyze energy-books", "step-search")


def undocumented(command: str, payload: Mapping[str, Any]) -> list[str]:
    """The keys of ``payload`` that ``command``'s schema does not document (the contract test wants none)."""
    return sorted(set(payload) - set(SCHEMAS[command]))


def shaped(command: str, payload: Mapping[str, Any]) -> dict[str, Any]:
    """``payload`` under ``command``'s schema: every documented key, in the schema's order, None where the
    payload has none; a key the schema misses still follows (a result is never dropped), and
    tests/cli/test_json_contract.py fails on it."""
    schema = SCHEMAS[command]
    return {**{key: payload.get(key) for key in schema}, **{k: payload[k] for k in undocumented(command, payload)}}


def emit(command: str, payload: Mapping[str, Any]) -> None:
    """Print ``payload`` as ``command``'s one compact JSON line on stdout (NaN and inf as null)."""
    from pawjump.cli.output import jsonable

    line = json.dumps(jsonable(shaped(command, payload)), allow_nan=False, separators=(",", ":"), default=str)
    sys.stdout.write(line + "\n")
    sys.stdout.flush()


def markdown() -> str:
    """docs/cli-json.md: each command's keys with their JSON type, unit and meaning."""
    lines = ["# The `--json` output of each command", "",
             "Every command that takes `--json` (all but `view`, which opens a window), and `analyze energy-books`, "
             "whose output is JSON without the option, prints **one compact JSON object on one line of stdout**; every "
             "key below is always present (`null` where a run has no value: no takeoff, no step, no `--plot`). "
             "Warnings, progress and the `wrote PATH: CAPTION` lines of the files written go to stderr, so "
             "`pawjump simulate --json | jq .jump_height_m` reads the object alone. Units are SI, in the key's "
             "name where it has one (`_m`, `_s`, `_rad_s`, ...); `-`: dimensionless or not a quantity.", "",
             "This page is generated from `pawjump.cli.contract.SCHEMAS` (`python -m pawjump.cli.contract > "
             "docs/cli-json.md`); `tests/cli/test_json_contract.py` runs each command and checks its output "
             "against it.", ""]
    for command, schema in SCHEMAS.items():
        lines += [f"## pawjump {command}", "", "| key | type | unit | meaning |", "|---|---|---|---|"]
        lines += [f"| `{key}` | {kind.replace('|', ' or ')} | {unit or '-'} | {meaning} |"
                  for key, (kind, unit, meaning) in schema.items()]
        lines.append("")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.stdout.write(markdown())
