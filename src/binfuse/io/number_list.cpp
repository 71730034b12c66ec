#include "binfuse/io/number_list.h"

#include <charconv>
#include <stdexcept>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace {

// Items between commas; a trailing comma ends the list ("1,2," is 1 and 2), an empty item inside
// it is kept (and refused by the callers).
std::vector<std::string> split(const std::string& spec) {
  std::vector<std::string> items;
  for (size_t start = 0; start < spec.size();) {
    const size_t comma = std::min(spec.find(',', start), spec.size());
    items.push_back(spec.substr(start, comma - start));
    start = comma + 1;
  }
  return items;
}

}  // namespace

std::vector<double> parse_numbers(const std::string& spec, size_t expected_count, const std::string& flag,
                                  const std::string& fix) {
  const std::string where = flag + " " + spec;
  std::vector<double> v;
  for (const std::string& item : split(spec)) {
    size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);
    } catch (const std::logic_error&) {
      used = 0;
    }
    require(used > 0 && used == item.size(), "'" + item + "' is not a number", where, fix);
    v.push_back(value);
  }
  require(expected_count == 0 || v.size() == expected_count,
          "expected " + std::to_string(expected_count) + " comma-separated numbers, got " + std::to_string(v.size()),
          where, fix);
  return v;
}

std::vector<size_t> parse_counts(const std::string& spec, bool positive, const std::string& flag,
                                 const std::string& fix) {
  std::vector<size_t> counts;
  for (const std::string& item : split(spec)) {
    size_t value = 0;
    const auto [ptr, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    require(!item.empty() && ec == std::errc() && ptr == item.data() + item.size() && (!positive || value > 0),
            "'" + item + "' is not a " + (positive ? "positive " : "") + "view count", flag + " " + spec, fix);
    counts.push_back(value);
  }
  return counts;
}

}  // namespace binfuse::io
