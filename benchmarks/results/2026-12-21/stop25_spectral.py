import sys, time, numpy as np
sys.path.insert(0, "/work/main/benchmarks")
import bench_kernel as bk
def hwm():
    for line in open('/proc/self/status'):
        if line.startswith('VmHWM'):
            return int(line.split()[1])
name = sys.argv[1]
s = bk.prepare(name, log=lambda *a: None)
s.run(50)
h0 = hwm(); print("VmHWM before [kB]", h0, flush=True)
from wetdem import stability as st
import scipy.sparse.linalg as sl
for k in range(3):
    t = time.perf_counter(); e = s.critical_timestep("spectral"); print("spectral", repr(e), time.perf_counter()-t, flush=True)
h1 = hwm(); print("VmHWM after [kB]", h1, "extra per particle [B]", (h1-h0)*1024/s.n, flush=True)
if len(sys.argv) > 2:
    t = time.perf_counter(); k, mass = st.stiffness_matrix(s); a = k.toarray() if s.n < 3000 else None
    from scipy.sparse import diags
    sc = diags(1/np.sqrt(mass)); A = (sc@k@sc).tocsr()
    v0 = np.random.default_rng(0).standard_normal(A.shape[0])
    w2 = sl.eigsh(A, k=1, which="LA", tol=1e-8, v0=v0, return_eigenvectors=False)[0]
    print("assembled", repr(2/np.sqrt(w2)), time.perf_counter()-t, flush=True)
