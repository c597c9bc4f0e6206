#pragma once
// `meshoffset batch`: many parts from a manifest, each offset in its own child process (a crash,
// a time or memory limit takes down that part only), results written atomically, resumable,
// and shardable for job arrays.

#include <string>
#include <string_view>
#include <vector>

namespace meshoffset::batch {

struct Part {
    int line = 0;             // 1-based line in the manifest
    std::string input;        // resolved against the manifest's folder
    std::string distance;     // "0.5" or "2%", as the offset command takes it
    std::string tolerance;    // may be empty
    std::string output;       // a plain file name in the output folder
};

//! CSV lines `input, distance[, tolerance[, output name]]`; blank lines and `#` comments are
//! skipped, and a first line whose first field is `input` is a header.
//! \throw InputError(usage) naming the line, for a malformed line or a repeated output name
std::vector<Part> read_manifest(const std::string& path);
//! The same from the manifest's text; inputs are resolved against \p base_dir (fuzzed).
std::vector<Part> parse_manifest(std::string_view text, const std::string& base_dir, const std::string& name);

struct Options {
    std::string manifest, out_dir;
    int jobs = 1;
    int shard = 0, shards = 1; // this run takes the parts whose index % shards == shard
    bool resume = false, eval = false, render = false, quiet = false;
    double part_timeout = 0; // seconds, 0 = none
    double part_memory = 0;  // MiB of address space, 0 = none
    int threads = 0;         // per part; 0 = the cores divided among the jobs
    std::string self;        // the meshoffset executable the children run
};

//! "I/N" with 0 <= I < N. \throw InputError(usage)
void parse_shard(const std::string& text, int& shard, int& shards);

//! Runs the batch; returns the exit code (0 all ok, ExitCode::some_failed otherwise).
int run(const Options& options);

} // namespace meshoffset::batch
