#pragma once
// A set of 64-bit keys (edge keys: two vertex ids) by open addressing in one array: ball pivoting
// and hole patching ask it for every edge they make, and std::unordered_set's node per key was
// 4-8 % of a small part's whole offset (perf on spool.off at 2 %).

#include <bit>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "index/fibonacci_hash.h"

namespace meshoffset {

class KeySet {
public:
    //! True if \p k was not in the set.
    bool insert(uint64_t k)
    {
        if (k == kEmpty) return !has_empty_ && (has_empty_ = true);
        if (2 * (size_ + 1) > slots_.size()) grow();
        size_t s = slot(k);
        if (slots_[s] == k) return false;
        slots_[s] = k, ++size_;
        return true;
    }
    bool count(uint64_t k) const
    {
        if (k == kEmpty) return has_empty_;
        return !slots_.empty() && slots_[slot(k)] == k;
    }

    //! Room for \p n keys without growing (growing rehashes every key: loading the slabs'
    //! 200 k edges into the seam pass grew the table 13 times).
    void reserve(size_t n)
    {
        size_t cap = slots_.empty() ? 32 : slots_.size();
        while (2 * (n + 1) > cap) cap *= 2;
        if (cap != slots_.size()) rehash(cap);
    }

private:
    static constexpr uint64_t kEmpty = ~uint64_t(0);
    size_t slot(uint64_t k) const
    {
        const size_t mask = slots_.size() - 1;
        size_t s = fibonacci_slot(k, shift_);
        while (slots_[s] != k && slots_[s] != kEmpty) s = (s + 1) & mask;
        return s;
    }
    void grow() { rehash(slots_.empty() ? 32 : 2 * slots_.size()); }
    //! \param cap a power of two
    void rehash(size_t cap)
    {
        std::vector<uint64_t> old(cap, kEmpty);
        old.swap(slots_);
        shift_ = 64 - std::countr_zero(cap);
        for (uint64_t k : old)
            if (k != kEmpty) slots_[slot(k)] = k;
    }
    std::vector<uint64_t> slots_;
    size_t size_ = 0;
    int shift_ = 64;
    bool has_empty_ = false;
};

} // namespace meshoffset
