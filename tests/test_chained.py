import numpy as np

from conftest import central_diff
from nhmm.kinematics.chained import chained_rhs, shift_to_target, unshift_from_target


def test_shift_round_trip_and_target(rng):
    for n in (3, 4, 5, 6):
        zs = rng.uniform(-1, 1, n)
        assert np.allclose(shift_to_target(zs, zs), 0, atol=1e-15)
        for _ in range(20):
            z = rng.uniform(-2, 2, n)
            assert np.allclose(unshift_from_target(shift_to_target(z, zs), zs), z, atol=1e-12)


def test_shift_keeps_chained_structure(rng):
    """If z follows the chained system with inputs w, so does x = shift(z) with the same w."""
    for n in (3, 4, 6):
        zs = rng.uniform(-1, 1, n)
        for _ in range(20):
            z = rng.uniform(-2, 2, n)
            w = rng.uniform(-1, 1, 2)
            zdot = np.asarray(chained_rhs(z, w))
            fd = central_diff(lambda s: shift_to_target(z + s * zdot, zs))
            assert np.allclose(chained_rhs(shift_to_target(z, zs), w), fd, rtol=1e-7, atol=1e-8)
