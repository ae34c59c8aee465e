import os, subprocess, sys
sys.path.insert(0, '/work/main/benchmarks')
import bench_kernel as bk, wetdem as wd
name, steps = sys.argv[1], int(sys.argv[2])
s = bk.prepare(name)
with wd.num_threads(1):
    s._core.run(100)  # warm-up, not instrumented: rebuild, bridges and slots formed
    subprocess.run(['callgrind_control', '-i', 'on', str(os.getpid())], check=True, capture_output=True)
    s._core.run(steps)
    subprocess.run(['callgrind_control', '-i', 'off', str(os.getpid())], check=True, capture_output=True)
print('done', s._core.rebuilds)
