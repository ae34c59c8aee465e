"""Interleaved A/B inside one process: pair records streamed or not, on the peers' scenes."""
import sys, time, statistics
sys.path.insert(0, "/work/main/benchmarks")
import bench_peers as BP, common as C, wetdem as wd
n = int(sys.argv[1]); th = int(sys.argv[2]); rounds = int(sys.argv[3]); steps = int(sys.argv[4])
names = sys.argv[5].split(",")
default = wd._core.get_stream_threshold()
packs = {}
for name in names:
    law = BP.SCENES[name]["packing"]
    if law not in packs: packs[law] = C.packing(n, law)
    p = packs[law]
    wet = BP.wet_setup(p, BP.SCENES[name]["water"]) if BP.SCENES[name]["water"] else None
    with wd.num_threads(th):
        s = BP.wetdem_scene(name, p, wet)
        s.run(20, keep_last_good=False)
        t = {"plain": [], "stream": []}
        for r in range(rounds):
            order = ("plain", "stream") if r % 2 == 0 else ("stream", "plain")
            for mode in order:
                wd._core.set_stream_threshold(2**62 if mode == "plain" else 0)
                t0 = time.perf_counter(); s.run(steps, chunk=steps, keep_last_good=False)
                t[mode].append((time.perf_counter() - t0) / steps * 1e6)
        wd._core.set_stream_threshold(default)
        s.run(1, keep_last_good=False)
        print(f"{name} n={n} thr={th}: step bytes {s._core.step_bytes/1e6:.1f} MB, default streams: {s._core.streamed_records}; "
              f"plain {min(t['plain']):.0f}/{statistics.median(t['plain']):.0f} us, stream {min(t['stream']):.0f}/{statistics.median(t['stream']):.0f} us; "
              f"speed x{min(t['plain'])/min(t['stream']):.3f} / x{statistics.median(t['plain'])/statistics.median(t['stream']):.3f}", flush=True)
