"""Bit-identical results: run to run, and across thread counts (fixed summation order)."""

import functools

import numpy as np
import pytest
from conftest import random_gas

import wetdem as wd


@functools.cache
def gas(n):  # (placing 9000 spheres at random takes most of a minute: once per module)
    return random_gas(n, 0.5e-3, 1.5e-3, solid_fraction=0.35, seed=5)


def sheared_run(threads, law="linear", n=2500, steps=3000, water=None, z_order=False):
    mat = (
        wd.Material.linear(young=50e6, friction_angle=0.5, restitution=0.6)
        if law == "linear"
        else wd.Material.hertz_mindlin(young=70e9, friction_angle=0.5, restitution=0.6)
    )
    pos, r, edge = gas(n)
    if z_order:  # as wetdem.packing's packings are
        o = wd.packing.spatial_order(pos, wd.PeriodicCell(edge))
        pos, r = pos[o], r[o]
    rng = np.random.default_rng(5)
    with wd.num_threads(threads):
        s = wd.Scene(
            pos,
            r,
            mat,
            wd.PeriodicCell(edge),
            velocities=rng.normal(0, 0.05, (n, 3)),
            local_damping=0.1,
        )
        if water is not None:
            s.wet(water)
        for k in range(3):
            s.set_stress_target(k, 5e3, gain=1.0, max_rate=20.0)
        s.run(steps)
        it = s.interactions()
    held = (int(it["in_contact"].sum()), int(it["bridge"].sum()), len(it["i"]))
    return held, (
        np.array(s.positions),
        np.array(s.velocities),
        np.array(s.angular_velocities),
        s.stress(),
    )


@pytest.mark.parametrize("law", ["linear", "hertz_mindlin"])
def test_same_run_twice_is_bit_identical(law):
    # reference: the previous run of the same input
    (_, a), (_, b) = sheared_run(2, law), sheared_run(2, law)
    for x, y in zip(a, b):
        np.testing.assert_array_equal(x, y)


# The pair loop runs on two threads from 4 fixed blocks of 2048 pairs on (kMinParallelBlocks,
# cpp/wetdem/reduce.hpp). These gases hold about 1.1 pairs a sphere: 2500 spheres stay on one
# thread (and test the particle pass only); 9000 spheres split their pair blocks between the
# threads (checked below), so that pairs written by both threads meet in one particle's sum.
PARALLEL_PAIRS = 4 * 2048  # kMinParallelBlocks x kReduceBlock


@pytest.mark.parametrize(
    "case",
    [
        dict(),
        dict(n=9000, steps=300, z_order=True),
        dict(n=9000, steps=300, law="hertz_mindlin", z_order=True),
        # drying path: bridges between pairs apart carry force too
        dict(
            n=9000,
            steps=150,
            z_order=True,
            water=wd.Water("toroidal", suction=20 * 0.0728 / 1e-3, path="drying"),
        ),
        # volume control: bridges form at contact from free liquid (serial events)
        dict(n=9000, steps=200, z_order=True, water=wd.Water("willett", water_content=0.02)),
    ],
    ids=["2500", "9000-z", "9000-z-hertz", "9000-z-drying", "9000-z-volume"],
)
def test_one_and_two_threads_bit_identical(case):
    # reference: the single-thread run; pair forces are summed per particle in pair order and
    # reductions use fixed blocks, so the thread count cannot change a bit
    (held, a), (held2, b) = sheared_run(1, **case), sheared_run(2, **case)
    # the run exercised the sums: contacts (and bridges, wet) were carrying force at its end
    assert held[0] > 0 and held == held2
    if "n" in case:  # (the 9000-sphere cases)
        assert held[2] >= PARALLEL_PAIRS  # the pair loop ran on both threads
    if "water" in case:
        assert held[1] > 0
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
