"""Bit-identical results: run to run, and across thread counts (fixed summation order)."""

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd


def sheared_run(threads, law="linear"):
    mat = (
        wd.Material.linear(young=50e6, friction_angle=0.5, restitution=0.6)
        if law == "linear"
        else wd.Material.hertz_mindlin(young=70e9, friction_angle=0.5, restitution=0.6)
    )
    pos, r, edge = random_gas(2500, 0.5e-3, 1.5e-3, solid_fraction=0.35, seed=5)
    rng = np.random.default_rng(5)
    with wd.num_threads(threads):
        s = wd.Scene(
            pos,
            r,
            mat,
            wd.PeriodicCell(edge),
            velocities=rng.normal(0, 0.05, (2500, 3)),
            local_damping=0.1,
        )
        for k in range(3):
            s.set_stress_target(k, 5e3, gain=1.0, max_rate=20.0)
        s.run(3000)
    return np.array(s.positions), np.array(s.velocities), s.stress()


@pytest.mark.parametrize("law", ["linear", "hertz_mindlin"])
def test_same_run_twice_is_bit_identical(law):
    # reference: the previous run of the same input
    a, b = sheared_run(2, law), sheared_run(2, law)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_one_and_two_threads_bit_identical():
    # reference: the single-thread run; pair forces are summed per particle in pair order and
    # reductions use fixed blocks, so the thread count cannot change a bit
    a, b = sheared_run(1), sheared_run(2)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


def test_thread_control():
    # reference: the values set
    old = wd.get_num_threads()
    with wd.num_threads(1):
        assert wd.get_num_threads() == 1
    assert wd.get_num_threads() == old
    with pytest.raises(ValueError, match="n must be"):
        wd.set_num_threads(0)
