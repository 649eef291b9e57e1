#pragma once
// A stage estimates what a job will hold before it allocates it and refuses the job with one
// line (exit code 2) when it cannot fit, rather than being killed by the system part way.
#include <cstdint>
#include <string>

namespace semap {

// Bytes this process can still allocate: the least of the machine's available memory
// (/proc/meminfo MemAvailable), the cgroup's headroom (memory.max - memory.current: a Slurm or
// container job's limit) and the address-space limit's headroom (ulimit -v). The environment
// variable SEMAP_MEMORY_LIMIT (bytes, or with K, M, G) caps it further, for a shared machine.
std::uint64_t memory_available();

// Throws InputError(file, "<what> needs about X GB, Y GB are available; <advice>") when `bytes`
// exceeds what is available. `file` names what set the job's size (the config, the input).
void require_memory(std::uint64_t bytes, const std::string& file, const std::string& what, const std::string& advice);

// "1.2 GB", "340 MB": for messages.
std::string human_bytes(std::uint64_t bytes);

}  // namespace semap
