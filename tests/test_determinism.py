"""Bit-identical results: run to run, and across thread counts (fixed summation order)."""

import contextlib
import functools
import subprocess
import sys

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


@contextlib.contextmanager
def stream_threshold(nbytes):
    """Process-wide streaming threshold of the pair records (cpp/wetdem/cache.hpp), restored."""
    old = wd._core.get_stream_threshold()
    wd._core.set_stream_threshold(nbytes)
    try:
        yield
    finally:
        wd._core.set_stream_threshold(old)


NEVER = 2**62  # more bytes than any step holds: plain stores


@pytest.mark.parametrize(
    "case",
    [
        dict(n=9000, steps=200, z_order=True),
        dict(
            n=9000,
            steps=120,
            z_order=True,
            water=wd.Water("toroidal", suction=20 * 0.0728 / 1e-3, path="drying"),
        ),
        dict(n=9000, steps=150, z_order=True, water=wd.Water("willett", water_content=0.02)),
    ],
    ids=["9000-z", "9000-z-drying", "9000-z-volume"],
)
def test_streamed_records_same_bits(case):
    # reference: the same run with plain stores on one thread. Streaming (above the last-level
    # cache, a 100 000-sphere scene) changes where a record is written, never its value; a
    # threshold of 0 streams at any size, so the default suite runs that path on both threads.
    with stream_threshold(NEVER):
        held, plain = sheared_run(1, **case)
    assert held[2] >= PARALLEL_PAIRS
    for threads in (1, 2):
        with stream_threshold(0):
            held_s, streamed = sheared_run(threads, **case)
        assert held_s == held
        for x, y in zip(plain, streamed):
            np.testing.assert_array_equal(x, y)


def test_stream_decision_and_step_bytes():
    # reference: the sizes of the arrays a dry periodic step holds, counted by hand (per sphere
    # 19 doubles of state and constants, 3 of the displacement reference and two CSR offsets;
    # per pair 2 int32 keys, 3 shift bytes, 3 doubles of spring, a flag byte, the normal force,
    # the 64-byte record and its b-side index)
    llc = wd._core.last_level_cache_bytes()
    assert llc >= 1 << 16  # a real cache, or the 32 MiB default
    # the default threshold: 3/4 of it (the crossover measured in benchmarks/RESULTS.md, stop 28)
    assert wd._core.default_stream_threshold() == llc // 4 * 3
    pos, r, edge = gas(2500)
    s = wd.Scene(pos, r, wd.Material.linear(young=50e6), wd.PeriodicCell(edge))
    for nbytes, streams in [(NEVER, False), (0, True)]:
        with stream_threshold(nbytes):
            s.run(2)
            assert s._core.streamed_records is streams
    n, npairs = s.n, len(s.interactions()["i"])
    assert npairs > 0
    expected = n * (19 + 3) * 8 + 2 * (n + 1) * 8 + npairs * (2 * 4 + 3 + 24 + 1 + 8 + 64 + 4)
    assert s._core.step_bytes == expected
    # the threshold is the step's bytes, not the particle count: one byte either side
    for nbytes, streams in [(expected, False), (expected - 1, True)]:
        with stream_threshold(nbytes):
            s.run(1)
            assert s._core.streamed_records is streams
    # a fresh process starts at the default (this one's tests may have moved it and put it back)
    code = "import wetdem as w; c = w._core; "
    code += "print(c.get_stream_threshold() - c.default_stream_threshold())"
    out = subprocess.run([sys.executable, "-c", code], cwd="/", capture_output=True, text=True)
    assert out.stdout.strip() == "0", out.stderr
