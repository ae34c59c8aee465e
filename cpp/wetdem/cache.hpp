// The last-level cache, and when the interaction loop streams its pair records past it.
// Streaming changes where a record is written (memory, not cache), never its value: the
// results are the same bits either way, on any machine.
#pragma once
#include <cstddef>

namespace wetdem {

// Taken when the machine does not say (not Linux, or no cache in sysfs): the L3 of the Zen 3
// VMs on which streaming was first measured (benchmarks/RESULTS.md, stop 19).
constexpr std::size_t kDefaultLastLevelCache = std::size_t{32} << 20;

// Size of one instance of the highest-level data cache [bytes], read once from Linux's sysfs
// (cpu0), as lscpu shows it; kDefaultLastLevelCache where that is missing.
std::size_t last_level_cache_bytes();

// Three quarters of the last-level cache. The step touches more than step_bytes counts (the
// cell list, the code, the other thread's data), and on the Zen 3 VM of stop 28 streaming
// already paid at 0.81 of its 32 MiB L3 and lost at 0.64 (benchmarks/RESULTS.md, stop 28).
std::size_t default_stream_threshold_bytes();

// The interaction loop streams its records when the arrays one step reads and writes
// (Scene::step_bytes) exceed this many bytes: then the records would not stay cached until
// the particle pass reads them, and a plain store first reads the line it overwrites.
// Process-wide; initially default_stream_threshold_bytes(). 0: always stream.
std::size_t stream_threshold_bytes();
void set_stream_threshold_bytes(std::size_t bytes);

}  // namespace wetdem
