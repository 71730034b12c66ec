// Open-addressing hash map from packed block keys to block slots (linear probing, power-of-two
// capacity). Faster than std::unordered_map for the per-frame allocation pass, and its iteration
// order never matters: blocks are enumerated in allocation order by SparseGrid.
#pragma once

#include <cstdint>
#include <vector>

namespace binfuse::fusion {

class BlockHashMap {
 public:
  static constexpr uint32_t kNotFound = 0xffffffffu;

  // Slot stored for `key`, or kNotFound.
  uint32_t find(uint64_t key) const {
    if (keys_.empty()) return kNotFound;
    for (size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      if (values_[i] == kNotFound) return kNotFound;
      if (keys_[i] == key) return values_[i];
    }
  }
  // Inserts key -> value unless key is present; returns the stored value.
  uint32_t insert(uint64_t key, uint32_t value) {
    if ((size_ + 1) * 2 > keys_.size()) grow();
    for (size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      if (values_[i] == kNotFound) {
        keys_[i] = key;
        values_[i] = value;
        ++size_;
        return value;
      }
      if (keys_[i] == key) return values_[i];
    }
  }
  size_t size() const { return size_; }
  size_t memory_bytes() const { return keys_.capacity() * sizeof(uint64_t) + values_.capacity() * sizeof(uint32_t); }
  void clear() {
    keys_.clear();
    values_.clear();
    size_ = 0;
    mask_ = 0;
  }

 private:
  static size_t hash(uint64_t key) {
    // splitmix64 finaliser: good avalanche for packed integer coordinates.
    key ^= key >> 30;
    key *= 0xbf58476d1ce4e5b9ULL;
    key ^= key >> 27;
    key *= 0x94d049bb133111ebULL;
    key ^= key >> 31;
    return static_cast<size_t>(key);
  }
  void grow() {
    const size_t capacity = keys_.empty() ? 1024 : keys_.size() * 2;
    std::vector<uint64_t> old_keys(capacity, 0);
    std::vector<uint32_t> old_values(capacity, kNotFound);
    old_keys.swap(keys_);
    old_values.swap(values_);
    mask_ = capacity - 1;
    size_ = 0;
    for (size_t i = 0; i < old_keys.size(); ++i)
      if (old_values[i] != kNotFound) insert(old_keys[i], old_values[i]);
  }

  std::vector<uint64_t> keys_;
  std::vector<uint32_t> values_;
  size_t mask_ = 0;
  size_t size_ = 0;
};

}  // namespace binfuse::fusion
