"""The settling memo: a process settles each model once, and a memo hit is exact.

Settling (:meth:`nhmm.plants.mujoco.configuration.Configuration._settle`) starts from
``mj_resetData`` and steps a deterministic simulator, so a model's settled values are a
function of the model's bytes alone: the memo must give them bit for bit, and leave the
scratch data as a fresh settle does (reset).
"""

from __future__ import annotations

import mujoco
import numpy as np

from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.plants.mujoco import configuration
from nhmm.plants.mujoco.plant import MujocoPlant


def _fresh(ratios: GearRatios) -> dict[str, float]:
    configuration._SETTLED.clear()
    return MujocoPlant(ratios).configuration.settled


def test_a_memo_hit_gives_the_fresh_settle_bit_for_bit() -> None:
    fresh = _fresh(GearRatios(1.0, 1.0))
    assert len(configuration._SETTLED) == 1
    hit = MujocoPlant(GearRatios(1.0, 1.0)).configuration.settled
    assert len(configuration._SETTLED) == 1  # the second plant did not settle again
    assert hit == fresh  # exact: the same numbers, not close ones
    assert _fresh(GearRatios(1.0, 1.0)) == fresh


def test_other_ratios_are_another_model_and_settle_on_their_own() -> None:
    configuration._SETTLED.clear()
    MujocoPlant(GearRatios(1.0, 1.0))
    MujocoPlant(GearRatios(2.0, 0.5))
    assert len(configuration._SETTLED) == 2


def test_a_memo_hit_leaves_the_scratch_data_reset() -> None:
    configuration._SETTLED.clear()
    MujocoPlant(GearRatios(1.0, 1.0))
    plant = MujocoPlant(GearRatios(1.0, 1.0))
    m = plant.model
    d = mujoco.MjData(m)
    d.qpos[:] += 0.1
    d.qvel[:] = 1.0
    d.time = 5.0
    configuration.Configuration(m, plant.index, GearRatios(1.0, 1.0), d)  # a hit, dirty data
    ref = mujoco.MjData(m)
    mujoco.mj_resetData(m, ref)
    np.testing.assert_array_equal(d.qpos, ref.qpos)
    np.testing.assert_array_equal(d.qvel, ref.qvel)
    assert d.time == ref.time
