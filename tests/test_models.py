"""Every MJCF model and scene: compiles, steps 2 s with no warning, finite, deterministic."""

import mujoco
import numpy as np
import pytest

from nhmm.kinematics.ncs_arm import GearRatios
from nhmm.model import Parts, build_model, models_dir

SCENES = sorted(models_dir().glob("*/scene.xml")) + sorted(models_dir().glob("*/[!s]*.xml"))


def rollout(m: mujoco.MjModel, seconds: float, seed: int = 0) -> np.ndarray:
    d = mujoco.MjData(m)
    rng = np.random.default_rng(seed)
    ctrl = rng.uniform(-0.2, 0.2, (int(seconds / m.opt.timestep), m.nu))
    out = []
    for u in ctrl:
        d.ctrl[:] = u
        mujoco.mj_step(m, d)
        out.append(d.qpos.copy())
    assert all(w.number == 0 for w in d.warning), [w.number for w in d.warning]
    return np.array(out)


@pytest.mark.parametrize("path", SCENES, ids=lambda p: f"{p.parent.name}/{p.name}")
def test_file_compiles_and_steps(path):
    m = mujoco.MjModel.from_xml_path(str(path))
    q = rollout(m, 2.0)
    assert np.all(np.isfinite(q))


@pytest.mark.parametrize("parts", list(Parts), ids=lambda p: p.value)
def test_composed_model_steps_and_is_deterministic(parts):
    rm = build_model(parts, GearRatios(0.8, 1.3))
    a = rollout(rm.model, 2.0, seed=3)
    b = rollout(rm.model, 2.0, seed=3)
    assert np.all(np.isfinite(a))
    assert np.array_equal(a, b)


def test_ratios_reach_the_equalities():
    m = build_model(Parts.BOTH, GearRatios(0.8, 1.3)).model
    slopes = {m.equality(i).name: m.eq_data[i][1] for i in range(m.neq)}
    assert slopes == {
        "ncs_arm/joint2_train": pytest.approx(-0.8),
        "ncs_arm/gear2_input_train": pytest.approx(1.0),
        "ncs_arm/joint3_train": pytest.approx(-1.3),
    }
