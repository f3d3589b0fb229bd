"""Presets for the behaviours beyond the thesis (`pawjump.behaviours.registry`): a behaviour, its values, the scene
and the robot they were found on, and what they do there (the claim the tests check on the measured
outcome). ``pawjump simulate --preset NAME`` runs one; ``pawjump animate --preset NAME`` draws it.

They sit beside the jump presets of `pawjump.parameters.PRESETS` (the thesis's eight-parameter sets,
which any robot and scene may use): a behaviour preset carries its robot and scene, since what it does
is a property of those. How each was found is in docs/capability.md. The scene is plain data (its kind
and the keyword arguments of `pawjump.plant.scene`'s constructor for it), so the CLI can list the presets
without loading MuJoCo.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

from pawjump.parameters import PARAMETER_NAMES, JumpParams, ParameterError
from pawjump.parameters import PRESETS as JUMP_PRESETS


@dataclass(frozen=True)
class BehaviourPreset:
    """One preset: ``behaviour`` with ``values`` (its own parameters and, for behaviours built on the
    five-phase jump, overrides of the ``jump`` preset), run on ``robot`` in the scene ``scene_kind``
    ("open", "box", "stairs", "drop") built with ``scene_args`` (`pawjump.plant.scene.box_scene` etc.'s keyword
    arguments, SI units) from ``start_speed_m_s``, timed to its step by ``timing`` for ``duration_s``;
    ``claim`` says what it does there, ``command`` the line that reproduces it."""

    name: str
    behaviour: str
    robot: str
    scene_kind: str
    scene_args: Mapping[str, float]
    claim: str
    values: Mapping[str, float] = field(default_factory=dict)
    jump: str = "optimized"
    start_speed_m_s: float = 0.0
    rolls_on_m_s: float = 1.0        # the least speed (m/s) the claim says it ends rolling at
    clean_landing: bool = False      # the claim: no wheel touches a face or edge for over 0.01 s
    timing: str = "run-up"           # how it is timed to its step (`pawjump.runs.scene.TIMINGS`)
    duration_s: float | None = None  # simulated time after any rolling, s (None: the behaviour's)

    @property
    def command(self) -> str:
        return f"pawjump simulate --preset {self.name} --json"


_ROLLING120_VALUES = {
    "delta_r1": 0.563524, "omega1": 40.6615, "t_f": 0.57497, "omega2": 73.8318, "t_r1": 0.599387, "omega3": 13.5997,
    "t_w": 0.728447, "t_r2": 0.781644, "roll_front_rad": -0.635884, "roll_rear_rad": 0.368394, "crouch_s": 0.163717,
    "land_delay_s": 0.24252, "swing_s": 0.0779404, "front_land_rad": -0.499944, "rear_land_rad": 0.66529,
    "land_speed_ratio": 1.00037, "spin_s": 0.34661}

# The 60 mm flight-law jump on the bundled PAW: the eight jump parameters (outside Table 5.4, inside
# parameters.WIDE_BOUNDS) and the flight law's, as the step search printed them, to 6 digits.
PAW_STEP60 = {"delta_r1": 0.3882, "omega1": 22.1019, "t_f": 0.610372, "omega2": 70.5689, "t_r1": 0.500066,
              "omega3": -108.633, "t_w": 0.814835, "t_r2": 0.550173, "law_delay_s": 0.06561,
              "front_law_rad": -0.277815, "rear_law_rad": -0.390122, "front_kp": -0.118824,
              "front_kd_s": -0.0702455, "rear_kp": -0.970779, "rear_kd_s": 0.0148582, "wheel_match": 0.625938}

# The 70 mm one (searched from PAW_STEP60's search onto a 70 mm box 3 m ahead at a 0.25 ms step), to 6 digits.
PAW_STEP70 = {"delta_r1": 0.405044, "omega1": 23.649, "t_f": 0.593475, "omega2": 63.8142, "t_r1": 0.500007,
              "omega3": -89.8167, "t_w": 0.798666, "t_r2": 0.556127, "law_delay_s": 0.0370434,
              "front_law_rad": -0.339503, "rear_law_rad": -0.594059, "front_kp": 0.172353,
              "front_kd_s": -0.0783956, "rear_kp": -0.447519, "rear_kd_s": 0.0274009, "wheel_match": 0.701118}


# The rolling jump onto a 150 mm box from a 0.5 m/s rolling start, timed by the approach, searched at a
# 0.25 ms step (docs/capability.md, "Timing by the approach"), to 6 digits.
APPROACH150_VALUES = {
    "delta_r1": 0.558189, "omega1": 39.1588, "t_f": 0.574076, "omega2": 75.5658, "t_r1": 0.616006,
    "omega3": 9.15688, "t_w": 0.729979, "t_r2": 0.784235, "roll_front_rad": -0.970442,
    "roll_rear_rad": 0.318075, "crouch_s": 0.157762, "land_delay_s": 0.240541, "swing_s": 0.0870688,
    "front_land_rad": -0.77456, "rear_land_rad": 0.671766, "land_speed_ratio": 0.898714, "spin_s": 0.274635}

_STEPDOWN150 = BehaviourPreset(
    "stepdown150", "step-down", "paw-light-drive", "drop", {"height_m": 0.15, "distance_m": 1.5},
    "rolls off a 150 mm platform edge 1.5 m ahead at 20 rad/s, lands on the floor below upright and "
    "rolls on (landed_on_step true, about 1 m/s)",
    values={"roll_speed_rad_s": 20.0})

BEHAVIOUR_PRESETS: dict[str, BehaviourPreset] = {p.name: p for p in (
    _STEPDOWN150,
    BehaviourPreset(
        "landing139", "landing-jump", "paw-light-drive", "open", {},
        "the optimized five-phase jump (139 mm) with the landing routine at its nominal values, on open "
        "ground: lands upright and rolls on at about 1.8 m/s"),
    BehaviourPreset(
        "step80", "landing-jump", "paw-light-drive", "box", {"height_m": 0.08, "distance_m": 2.0},
        "the landing jump timed from the distance onto an 80 mm box 2 m ahead: the front wheels land on its "
        "top, the rear tyres roll over its corner (about 0.04 s); it ends on the top upright and rolls on "
        "(obstacle_cleared and landed_on_step true, about 2 m/s)"),
    BehaviourPreset(
        "rolling120", "rolling-jump", "paw-light-drive", "box", {"height_m": 0.12, "distance_m": 3.0},
        "rolling at 1 m/s into the landing jump, timed onto a 120 mm box 3 m ahead: the front wheels land on "
        "its top, the rear tyres roll over its corner (about 0.05 s); it ends on the top upright and rolls "
        "on (about 2.2 m/s); the same values do so from 0, 0.25, 0.5 and 0.75 m/s "
        "(found by `python -m pawjump.optimize.step_search --behaviour rolling-jump --height 0.12 "
        "--distance 2.5 --start-speed 1.0 --population 10 --generations 10 --seed 1`)",
        values=_ROLLING120_VALUES, start_speed_m_s=1.0),
    BehaviourPreset(
        "land150", "flight-law-jump", "paw-light-drive", "box", {"height_m": 0.15, "distance_m": 2.5},
        "the five-phase jump with the flight law (hip feedback on pitch from the rear takeoff, wheel speed "
        "matching), timed onto a 150 mm box 2.5 m ahead: all four wheels land on the top, a rear tyre "
        "brushing its edge (about 0.02 s; 0.003 s, a clean landing, under round 4's box contact), upright, "
        "and it rolls on slowly (about 0.6 m/s) (found by `python -m pawjump.optimize.step_search --behaviour "
        "flight-law-jump --height 0.15 --distance 2.5 --population 10 --generations 15 --seed 1 --freeze ...` "
        "under round 4's box contact, docs/capability.md)",
        values={"delta_r1": 0.540642, "omega1": 31.837517, "t_f": 0.563405, "omega2": 70.567124, "t_r1": 0.652217,
                "omega3": -8.351973, "t_w": 0.727748, "t_r2": 0.788405, "law_delay_s": 0.054976,
                "front_law_rad": 0.444292, "rear_law_rad": -0.591928, "front_kp": 0.773903, "front_kd_s": 0.229024,
                "rear_kp": 1.254467, "rear_kd_s": 0.066969, "wheel_match": 0.575434},
        rolls_on_m_s=0.2),
    BehaviourPreset(
        "approach150", "rolling-jump", "paw-light-drive", "box", {"height_m": 0.15, "distance_m": 2.5},
        "the rolling jump from a rolling start at 0.5 m/s, approached at that speed and timed from the "
        "distance (`--timing approach`): the same jump from every distance of 1.5 to 4 m onto a 150 mm box; "
        "the front wheels land on its top, the rear tyres roll over its corner (about 0.06 s), and it ends "
        "on the top upright, rolling on at about 1.8 m/s (found by `python -m pawjump.optimize.step_search "
        "--behaviour rolling-jump --height 0.15 --distance 2.5 --start-speed 0.5 --timing approach "
        "--duration 2.5 --timestep 0.00025 --max-face-contact 0.1 ...`, docs/capability.md)",
        values=APPROACH150_VALUES, start_speed_m_s=0.5, timing="approach", duration_s=2.5),
    BehaviourPreset(
        "stairs150", "rolling-jump", "paw-light-drive", "stairs",
        {"steps": 2, "rise_m": 0.15, "tread_m": 4.0, "distance_m": 2.5},
        "approach150's jump once per step up two 150 mm steps with 4 m treads: after landing on the first "
        "top it slows back to 0.5 m/s and settles (`scene_run.approach_stairs_run`), and the same jump, timed "
        "by its approach, takes it onto the second; it ends on the last top upright, rolling on at about "
        "1.8 m/s (the rear tyres roll over each corner, about 0.06 s each)",
        values=APPROACH150_VALUES, start_speed_m_s=0.5, timing="approach", duration_s=2.5),
    # The bundled PAW (robot "paw": physical geometry, motors, amplifiers, battery and belts);
    # docs/capability.md, "On the bundled PAW".
    replace(_STEPDOWN150, name="paw-stepdown150", robot="paw",
            claim="stepdown150's values on the bundled PAW: " + _STEPDOWN150.claim),
    BehaviourPreset(
        "paw-step60", "flight-law-jump", "paw", "box", {"height_m": 0.06, "distance_m": 2.5},
        "the bundled PAW onto a 60 mm box 2.5 m ahead, timed from the distance: the flight-law jump from the "
        "physical-wide jump's values, searched; the front wheels are lifted over the face by the body's pitch "
        "and land on the top, the rear wheels hop after them, grazing the corner for under 0.01 s; it ends on "
        "the top upright and rolls on (about 1 m/s); the same values do so from 1.5 to 4 m (found by "
        "`python -m pawjump.optimize.step_search --robot paw --behaviour flight-law-jump --jump physical-wide "
        "--bounds wide --graded-face --height 0.06 ...`, docs/capability.md)",
        values=PAW_STEP60, jump="physical-wide", clean_landing=True, rolls_on_m_s=0.8),
    BehaviourPreset(
        "paw-step70", "flight-law-jump", "paw", "box", {"height_m": 0.07, "distance_m": 3.0},
        "the bundled PAW onto a 70 mm box 3 m ahead, timed from the distance: the flight-law jump searched from "
        "paw-step60's search at a 0.25 ms step; as there the front wheels are lifted onto the top (their tyres "
        "grazing the corner for under 0.01 s) and the rear wheels hop after them; it ends on the top upright "
        "and rolls on (about 1.2 m/s); the same values do so from 1.5 to 4 m, and at 0.5, 0.25 and 0.125 ms "
        "steps (found by `python -m pawjump.optimize.step_search --robot paw --behaviour flight-law-jump "
        "--jump physical-wide --bounds wide --graded-face --height 0.07 --distance 3.0 --timestep 0.00025 ...`, "
        "docs/capability.md)",
        values=PAW_STEP70, jump="physical-wide", clean_landing=True),
    BehaviourPreset(
        "paw-rolling60", "rolling-flight-law-jump", "paw", "box", {"height_m": 0.06, "distance_m": 2.5},
        "paw-step60's values from a rolling start at 1 m/s (the rolling pose and crouch at their nominal "
        "values): onto the 60 mm box 2.5 m ahead without touching its face or edge for more than 0.01 s, "
        "upright, rolling on at about 1 m/s; the same from 0 and 0.5 m/s",
        values=PAW_STEP60, jump="physical-wide", start_speed_m_s=1.0, clean_landing=True, rolls_on_m_s=0.8),
    BehaviourPreset(
        "paw-rolling70", "rolling-flight-law-jump", "paw", "box", {"height_m": 0.07, "distance_m": 3.0},
        "paw-step70's values from a rolling start at 1 m/s (the rolling pose and crouch at their nominal "
        "values): onto the 70 mm box 3 m ahead without touching its face or edge for more than 0.01 s, "
        "upright, rolling on at about 1.2 m/s; the same from 0 and 0.5 m/s",
        values=PAW_STEP70, jump="physical-wide", start_speed_m_s=1.0, clean_landing=True),
    BehaviourPreset(
        "paw-stairs60", "rolling-flight-law-jump", "paw", "stairs",
        {"steps": 2, "rise_m": 0.06, "tread_m": 3.0, "distance_m": 2.5},
        "paw-rolling60's jump from a rolling start at 0.5 m/s, once per step up two 60 mm steps with 3 m "
        "treads, each timed by its approach (`--timing approach`; `scene_run.approach_stairs_run`, the "
        "flight law re-armed on each jump's own takeoff): both steps climbed without a tyre on a face or "
        "edge for more than about 0.005 s each, ending on the last top upright, rolling on slowly "
        "(about 0.4-0.5 m/s)",
        values=PAW_STEP60, jump="physical-wide", start_speed_m_s=0.5, timing="approach", rolls_on_m_s=0.2),
)}


# the scene options that may replace a preset's scene values: option name -> (scene kind, scene argument)
SCENE_OPTIONS: dict[str, tuple[str, str]] = {
    "obstacle_height": ("box", "height_m"), "obstacle_length": ("box", "length_m"),
    "steps": ("stairs", "steps"), "step_rise": ("stairs", "rise_m"), "step_tread": ("stairs", "tread_m"),
    "drop": ("drop", "height_m"), "obstacle_distance": ("", "distance_m"),
}
_SCENE_DEFAULTS = {"box": {"length_m": 3.0}, "stairs": {"rise_m": 0.15, "tread_m": 0.5}, "drop": {}}


def preset_scene(preset: BehaviourPreset, overrides: Mapping[str, float]) -> tuple[str, dict[str, float]]:
    """(scene kind, scene arguments) of ``preset`` with ``overrides`` (`SCENE_OPTIONS` names, SI units)
    replacing its values: the preset's own scene where no option names another kind, else the named
    kind built from the options (and the preset's distance to its first face when they give none)."""
    unknown = sorted(set(overrides) - set(SCENE_OPTIONS))
    if unknown:
        raise ParameterError(f"scene option: unknown {unknown[0]!r}; allowed: {', '.join(SCENE_OPTIONS)}")
    kinds = sorted({SCENE_OPTIONS[n][0] for n in overrides} - {""})
    if len(kinds) > 1:
        raise ParameterError(f"preset {preset.name}: the options name two scenes ({' and '.join(kinds)}); choose one")
    kind = kinds[0] if kinds else preset.scene_kind
    if kind == "open":
        if overrides:
            raise ParameterError(f"preset {preset.name}: its scene is open ground; --obstacle-distance needs "
                                 "--obstacle-height, --steps or --drop")
        return kind, {}
    args = dict(preset.scene_args) if kind == preset.scene_kind else {
        **_SCENE_DEFAULTS[kind], **({"distance_m": preset.scene_args["distance_m"]} if "distance_m" in preset.scene_args else {})}
    args.update({SCENE_OPTIONS[n][1]: v for n, v in overrides.items()})
    missing = {"box": ("height_m", "distance_m"), "stairs": ("steps", "distance_m"), "drop": ("height_m", "distance_m")}[kind]
    absent = [a for a in missing if a not in args]
    if absent:
        raise ParameterError(f"preset {preset.name}: a {kind} scene needs {', '.join(absent)} (give --obstacle-distance)")
    return kind, args


def behaviour_preset(name: str) -> BehaviourPreset:
    """The behaviour preset ``name``; ParameterError listing every preset (`unknown_preset`) for any other
    name, and saying so where ``name`` is a jump-parameter preset."""
    try:
        return BEHAVIOUR_PRESETS[name]
    except KeyError:
        if name in JUMP_PRESETS:
            raise ParameterError(f"preset: {name!r} is a jump-parameter preset, not a behaviour preset; "
                                 f"behaviour presets: {', '.join(BEHAVIOUR_PRESETS)}") from None
        raise unknown_preset(name) from None


# ------------------------------------------------------------------------------- the one preset namespace

# What the thesis's jump-parameter presets (`pawjump.parameters.PRESETS`) carry: the robot and scene they
# are run on by default (any robot and scene may use them) and what they do there (docs/calibration.md).
JUMP_PRESET_CLAIMS: dict[str, str] = {
    "manual": "Table 5.3's hand-tuned jump on open ground; on the bundled PAW it does not take off (0 mm; "
              "thesis 93 mm): try physical-wide, or --robot paw-light-drive",
    "optimized": "Table 5.5's optimized jump on open ground; on the bundled PAW it does not take off (0 mm; "
                 "thesis 166 mm): try physical-wide, or --robot paw-light-drive",
    "optimized-deg": "Table 5.5 with delta_r1 read as 53.6 degrees, on open ground",
    "physical-wide": "the bundled PAW's best jump with timing outside Table 5.4's bounds, on open ground: "
                     "it takes off and crosses about 66 mm",
}


@dataclass(frozen=True)
class Preset:
    """One entry of the preset namespace (`PRESETS`): a ``kind`` "jump" preset (the eight parameters
    ``params``) or "behaviour" preset (``behaviour``), each with the robot and scene it runs on by
    default and what it does there (``claim``). ``params`` is the eight jump parameters it runs: for a
    behaviour preset its ``jump`` preset with its own overrides of them."""

    name: str
    kind: str
    robot: str
    scene_kind: str
    scene_args: Mapping[str, float]
    claim: str
    params: JumpParams
    behaviour: BehaviourPreset | None = None

    @property
    def command(self) -> str:
        return f"pawjump simulate --preset {self.name} --json"


def _jump_values(p: BehaviourPreset) -> JumpParams:
    return JUMP_PRESETS[p.jump].replace(**{k: v for k, v in p.values.items() if k in PARAMETER_NAMES})


def _entries() -> dict[str, Preset]:
    out = {name: Preset(name, "jump", "paw", "open", {}, JUMP_PRESET_CLAIMS.get(name, ""), params)
           for name, params in JUMP_PRESETS.items()}
    out.update({name: Preset(name, "behaviour", p.robot, p.scene_kind, dict(p.scene_args), p.claim,
                             _jump_values(p), p) for name, p in BEHAVIOUR_PRESETS.items()})
    return out


def unknown_preset(name: str) -> ParameterError:
    """The error for a name that is no preset: it lists them all, jump-parameter and behaviour presets."""
    return ParameterError(f"preset: unknown {name!r}; jump presets: {', '.join(JUMP_PRESETS)}; "
                          f"behaviour presets: {', '.join(BEHAVIOUR_PRESETS)} (each with its robot and scene)")


class PresetNamespace(Mapping):
    """Every preset under one name: ``PRESETS["manual"]`` is the `JumpParams` of a jump-parameter preset
    (so ``pawjump.simulate(PRESETS["manual"])`` runs it), ``PRESETS["paw-step70"]`` the `BehaviourPreset`
    (run it with `pawjump.runs.scene.preset_run`); ``PRESETS.entry(name)`` is the `Preset` record of
    either, with its robot, scene and claim. ``PRESETS.jump`` and ``PRESETS.behaviours`` are the two
    tables. An unknown name raises a KeyError (and `entry` a ParameterError) that lists every preset."""

    def __init__(self) -> None:
        self._entries = _entries()
        self.jump: Mapping[str, JumpParams] = JUMP_PRESETS
        self.behaviours: Mapping[str, BehaviourPreset] = BEHAVIOUR_PRESETS

    def __getitem__(self, name: str) -> JumpParams | BehaviourPreset:
        if name in JUMP_PRESETS:
            return JUMP_PRESETS[name]
        if name in BEHAVIOUR_PRESETS:
            return BEHAVIOUR_PRESETS[name]
        raise KeyError(str(unknown_preset(name)))

    def __iter__(self):
        return iter(self._entries)

    def __len__(self) -> int:
        return len(self._entries)

    def __repr__(self) -> str:
        return f"PresetNamespace({', '.join(self._entries)})"

    def entry(self, name: str) -> Preset:
        try:
            return self._entries[name]
        except KeyError:
            raise unknown_preset(name) from None

    def jump_params(self, name: str) -> JumpParams:
        """The eight jump parameters preset ``name`` runs (a behaviour preset's with its overrides)."""
        return self.entry(name).params

    def is_behaviour(self, name: str) -> bool:
        return name in BEHAVIOUR_PRESETS


PRESETS = PresetNamespace()
PRESET_NAMES: tuple[str, ...] = tuple(PRESETS)


def preset_entry(name: str) -> Preset:
    """The `Preset` record of any preset ``name``; ParameterError listing every preset for another name."""
    return PRESETS.entry(name)


def jump_preset(name: str) -> JumpParams:
    """The eight jump parameters of any preset ``name`` (a behaviour preset's: its jump preset with its
    own overrides); ParameterError listing every preset for another name."""
    return PRESETS.jump_params(name)


def presets_help() -> str:
    """The help text of every ``--preset`` option: both kinds of preset, by name."""
    return (f"Preset: a jump-parameter preset ({', '.join(JUMP_PRESETS)}) or a behaviour preset with its robot "
            f"and scene ({', '.join(BEHAVIOUR_PRESETS)}; docs/capability.md).")
