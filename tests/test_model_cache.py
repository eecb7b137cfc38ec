"""The model built from the per-process spec cache is the reference's model, bit for bit.

:func:`nhmm.model.build_model` edits a copy of the nominal spec parsed once; the
reference (:func:`nhmm.model.compose_xml`) has dm_control write the edited MJCF text.
Both must compile to the same ``mj_saveModel`` bytes for any ratios and scales: the
same attribute values by the same arithmetic (dm_control writes floats with 17
significant digits, which read back exactly), so exact equality is what holds.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import ModelScales, Parts, build_model, compose_xml


def saved(m: mujoco.MjModel) -> bytes:
    buf = np.zeros(mujoco.mj_sizeModel(m), dtype=np.uint8)
    mujoco.mj_saveModel(m, None, buf)
    return buf.tobytes()


def random_scales(rng: np.random.Generator) -> tuple[GearRatios, ModelScales]:
    """Ratios and every scale off nominal (a friction left at the MJCF's value half the time)."""

    def u(lo: float, hi: float) -> float:
        return float(rng.uniform(lo, hi))

    ratios = GearRatios(u(0.5, 1.5), u(0.5, 1.5))
    scales = ModelScales(
        train_stiffness=u(0.3, 1.0),
        link_mass=u(0.5, 2.0),
        chassis_mass=u(0.5, 2.0),
        inertia=u(0.5, 2.0),
        floor_friction=u(0.2, 1.5) if rng.random() < 0.5 else None,
        gear_friction=u(0.2, 1.5) if rng.random() < 0.5 else None,
        torque_limit=u(0.3, 2.0),
        wheel_radius=u(0.8, 1.2),
    )
    return ratios, scales


@pytest.mark.parametrize("parts", list(Parts), ids=lambda p: p.value)
def test_cached_build_equals_the_reference_bit_for_bit(parts):
    rng = np.random.default_rng(27)
    cases = [(GearRatios(1.0, 1.0), None)] + [random_scales(rng) for _ in range(6)]
    for ratios, scales in cases:
        fresh = mujoco.MjModel.from_xml_string(compose_xml(parts, ratios, scales))
        cached = build_model(parts, ratios, scales)
        assert saved(cached.model) == saved(fresh), (parts, ratios, scales)
        reference = build_model(parts, ratios, scales, cached=False)
        assert saved(reference.model) == saved(fresh)
        assert cached.xml == reference.xml  # the text the recorders hash


def test_a_perturbed_build_leaves_the_cache_nominal():
    """Edits go to a copy: a nominal model built after a perturbed one is the nominal one."""
    nominal = saved(build_model(Parts.BOTH, GearRatios(1.0, 1.0)).model)
    build_model(Parts.BOTH, GearRatios(0.7, 1.2), ModelScales(link_mass=2.0, wheel_radius=1.1))
    assert saved(build_model(Parts.BOTH, GearRatios(1.0, 1.0)).model) == nominal


def test_the_edits_reach_the_model():
    """Not a vacuous equality: a perturbed model differs from the nominal one where asked."""
    nominal = build_model(Parts.BOTH, GearRatios(1.0, 1.0)).model
    m = build_model(Parts.BOTH, GearRatios(0.8, 1.0), ModelScales(torque_limit=0.5)).model
    assert saved(m) != saved(nominal)
    eq = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "ncs_arm/joint2_train")
    assert m.eq_data[eq][1] == -0.8
    assert np.array_equal(m.actuator_ctrlrange, 0.5 * nominal.actuator_ctrlrange)
