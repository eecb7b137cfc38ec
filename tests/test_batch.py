import numpy as np

from conftest import base_scenario
from nhmm.batch import simulate_platform_astolfi
from nhmm.control.astolfi import AstolfiLaw
from nhmm.run import simulate
from nhmm.scenario import parse_scenario


def test_batch_equals_single_runs(rng):
    """Every batched trajectory equals the single-run kinematic plant's (same RK4) to 1e-12."""
    starts = np.column_stack((rng.uniform(-2, 2, (5, 2)), rng.uniform(-2.5, 2.5, 5)))
    law = AstolfiLaw.from_poles(3, 1.0)
    batch = simulate_platform_astolfi(starts, law, dt=0.001, steps=2000, keep_trajectory=True)
    assert batch.trajectory is not None
    for i, s in enumerate(starts):
        sc = parse_scenario(
            base_scenario(
                duration=2.0,
                platform={"start": s.tolist(), "controller": {"kind": "astolfi", "k": 1.0}},
            )
        )
        res = simulate(sc, progress=False)
        assert np.allclose(batch.trajectory[:, i], res.q[:, :3], rtol=0, atol=1e-12)
