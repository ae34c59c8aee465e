// A dependent chain of integer additions (one a cycle on any core that issues one add a cycle),
// timed on one thread, on two threads at once, and on one again (the first two after untimed
// warm-ups: an idle vCPU's first tens of milliseconds ran at half speed): how fast each vCPU runs
// now, with and without the other busy. On a shared VM both change within seconds, whatever the
// load the guest sees (a busy host sibling of a vCPU's core shows no steal time). Prints one JSON
// line:
// {"alone": [G adds/s before, after], "together": [G adds/s of thread 0, of thread 1]}.
// Built and run by probe/vcpu.py; not part of wetdem.
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

static double chain_rate(long n) {
  long x = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (long i = 0; i < n; ++i) {
    x += 1;
    asm volatile("" : "+r"(x));  // (kept in a register, one add after the other)
  }
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return x / t * 1e-9;
}

int main(int argc, char** argv) {
  const long n = argc > 1 ? std::atol(argv[1]) : 50000000;
  chain_rate(n);  // (warm-up)
  const double before = chain_rate(n);
  double together[2] = {0.0, 0.0};
  // Both threads warm up together first. Without that, the second vCPU woke from idle inside
  // the timed run, and on the Zen 3 VM of stop 28 both threads read about half their speed
  // alone (1.5 against 3.2 G adds/s), where a run that had both warm read 2.3-3.2 a second
  // later (benchmarks/RESULTS.md, stop 28).
#pragma omp parallel num_threads(2)
  {
    chain_rate(n);
#pragma omp barrier
    together[omp_get_thread_num()] = chain_rate(n);
  }
  const double after = chain_rate(n);
  std::printf("{\"alone\": [%.4f, %.4f], \"together\": [%.4f, %.4f]}\n", before, after, together[0],
              together[1]);
  return 0;
}
