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


@pytest.mark.parametrize("parts", [Parts.PLATFORM, Parts.BOTH])
def test_drive_wheels_carry_most_of_the_weight(parts):
    """The loaded drive axle (models/unicycle/README.md): at rest, from MuJoCo's contact
    forces, at least 75 % of the robot's weight is on the two drive wheels (the sprung rear
    caster lifts; wheels and front caster then carry it as a three-point support)."""
    from nhmm.control.base import Hold, RobotController
    from nhmm.control.dynamic import ExactLinearization
    from nhmm.plants.mujoco.plant import MujocoPlant

    plant = MujocoPlant(GearRatios(1.0, 1.0), parts, dynamic=ExactLinearization(200.0))
    m, d = plant.model, plant.data
    plant.reset(np.zeros(8))
    hold = RobotController(Hold(), Hold())  # the motors hold the arm up (it falls unpowered)
    for _ in range(1000):
        plant.step(hold, 0.001)
    normal: dict[str, float] = {}
    f6 = np.zeros(6)
    for i in range(d.ncon):
        c = d.contact[i]
        names = {m.geom(c.geom1).name, m.geom(c.geom2).name}
        if "floor" in names:
            mujoco.mj_contactForce(m, d, i, f6)
            (other,) = names - {"floor"}
            normal[other] = normal.get(other, 0.0) + f6[0]
    weight = float(np.sum(m.body_mass)) * -m.opt.gravity[2]
    assert sum(normal.values()) == pytest.approx(weight, rel=1e-3)  # nothing else holds it
    wheels = sum(v for k, v in normal.items() if k.endswith("_wheel"))
    assert wheels >= 0.75 * weight
