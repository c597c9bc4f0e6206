#pragma once
// Deterministic parallel loops over index ranges (TBB stays in parallel.cpp). Bodies must write
// only to index-addressed outputs; results then do not depend on the thread count.

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace meshoffset {

//! Runs body(begin, end) over disjoint chunks covering [0, n); sequential below \p grain.
void parallel_for(size_t n, const std::function<void(size_t, size_t)>& body, size_t grain = 256);

//! Runs each job once, several at a time (arrays grown one a job: zero-filling them is the first
//! touch of their pages, which costs most where they are fresh from the host).
void parallel_jobs(const std::vector<std::function<void()>>& jobs);

//! Keeps the indices of [0, n) that \p keep(i) takes, in order, in parallel: counted chunk by
//! chunk, then \p grow(kept) (the caller sizes its arrays), then \p put(i, to) for each kept i and
//! its place to among the kept ones. Chunks of 16 k whatever the thread count.
template <class Keep, class Grow, class Put> void parallel_compact(size_t n, const Keep& keep, const Grow& grow, const Put& put)
{
    constexpr size_t kChunk = size_t(1) << 14;
    const size_t chunks = (n + kChunk - 1) / kChunk;
    std::vector<size_t> before(chunks + 1, 0); // kept indices before each chunk
    parallel_for(chunks, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c)
            for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) before[c + 1] += keep(i) ? 1 : 0;
    }, 1);
    for (size_t c = 0; c < chunks; ++c) before[c + 1] += before[c];
    grow(before[chunks]);
    parallel_for(chunks, [&](size_t b, size_t e) {
        for (size_t c = b; c < e; ++c) {
            size_t to = before[c];
            for (size_t i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
                if (keep(i)) put(i, to++);
        }
    }, 1);
}

//! Sorts 16-byte records by their first 8 bytes then the next 8 (keys must be unique, so the
//! order is fully determined whatever the thread count).
void parallel_sort_pairs(std::vector<std::pair<uint64_t, uint64_t>>& v);

//! Caps the worker threads of every parallel loop while it lives; 0 leaves them uncapped.
class ThreadLimit {
public:
    //! \param name how the user gave the count ("--threads"), for the message.
    //! \throw InputError(usage) for a negative count
    ThreadLimit(int threads, const std::string& name);
    ~ThreadLimit();
    ThreadLimit(const ThreadLimit&) = delete;
    ThreadLimit& operator=(const ThreadLimit&) = delete;

private:
    struct Control;
    std::unique_ptr<Control> control_;
};

} // namespace meshoffset
