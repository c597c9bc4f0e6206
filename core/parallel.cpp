#include "parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "error.h"

namespace meshoffset {

void parallel_for(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain)
{
    if (n <= grain) {
        if (n) body(0, n);
        return;
    }
    tbb::parallel_for(tbb::blocked_range<size_t>(0, n, grain),
                      [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

void parallel_jobs(const std::vector<std::function<void()>>& jobs)
{
    parallel_for(jobs.size(), [&](size_t b, size_t e) {
        for (size_t k = b; k < e; ++k) jobs[k]();
    }, 1);
}

void parallel_sort_pairs(std::vector<std::pair<uint64_t, uint64_t>>& v) { tbb::parallel_sort(v.begin(), v.end()); }

struct ThreadLimit::Control {
    explicit Control(size_t threads) : control(tbb::global_control::max_allowed_parallelism, threads) {}
    tbb::global_control control;
};

ThreadLimit::ThreadLimit(int threads, const std::string& name)
{
    if (threads < 0) throw InputError(ExitCode::usage, name + " must be >= 0");
    if (threads > 0)
        control_ = std::make_unique<Control>(size_t(threads));
}

ThreadLimit::~ThreadLimit() = default;

} // namespace meshoffset
