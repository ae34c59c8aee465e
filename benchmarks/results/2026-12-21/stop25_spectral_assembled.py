import sys, time, resource, numpy as np
sys.path.insert(0, "/work/main/benchmarks")
import bench_kernel as bk
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM') or line.startswith('VmRSS'):
            print(line.strip(), flush=True)
name = sys.argv[1]
s = bk.prepare(name, log=lambda *a: None)
s.run(50)
hwm()
t = time.perf_counter(); b = s.critical_timestep(); print("gershgorin", b, time.perf_counter()-t, flush=True)
import resource
for k in range(2):
    t = time.perf_counter(); e = s.critical_timestep("spectral"); print("spectral", e, e/b, time.perf_counter()-t, flush=True)
hwm()
