"""The profile is packed as the kernel reaches it (issue 25): the rows are `Profile.packed`'s, and a
run that stops early never packs the rows past its first chunk."""

import numpy as np

from pawjump.parameters import PRESETS, random_params
from pawjump.plant import kernel
from pawjump.runs.jump import Scenario, jump_only, jump_setup, jump_stop_rule, robot_for_scenario


def test_rows_packed_in_pieces_are_the_whole_packing():
    p = random_params(1, seed=2)[0]
    _, profile, _ = jump_setup(p, robot_for_scenario(None, Scenario()), Scenario())
    whole = profile.packed()
    out, fill = profile.packed_lazily()
    for k in (0, 1, 7, 7, 1000, 2400, len(out) + 50):
        fill(k)
    assert np.array_equal(out, whole)


def test_a_run_that_stops_early_packs_only_its_first_chunk(monkeypatch):
    scenario = jump_only(Scenario())
    p = PRESETS["manual"]
    plant, profile, qpos0 = jump_setup(p, robot_for_scenario(None, scenario), scenario)
    filled = []
    real = type(profile).packed_lazily

    def watched(self):
        out, fill = real(self)

        def counting(k):
            filled.append(min(k, len(out)))
            fill(k)
        return out, counting

    monkeypatch.setattr(type(profile), "packed_lazily", watched)
    outcome = kernel.run_profile(plant, profile, qpos0, stop=jump_stop_rule(p, scenario))
    assert len(outcome.log) < kernel.FIRST_CHUNK_STEPS < len(profile.time_s)
    assert filled == [kernel.FIRST_CHUNK_STEPS]
