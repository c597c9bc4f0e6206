#pragma once
// Deterministic parallel loops over index ranges (TBB stays in parallel.cpp). Bodies must write
// only to index-addressed outputs; results then do not depend on the thread count.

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
