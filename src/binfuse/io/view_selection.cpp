#include "binfuse/io/view_selection.h"

#include <algorithm>
#include <charconv>

#include "binfuse/core/error.h"
#include "binfuse/io/robi.h"

namespace binfuse::io {
namespace {

bool parse_size(const std::string& text, size_t& out) {
  if (text.empty()) return false;
  const auto* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::vector<size_t> select_views(const std::string& spec, const std::vector<std::string>& names,
                                 const std::string& where) {
  const size_t n = names.size();
  require(n > 0, "the input has no views", where, "check the input folder or manifest");
  if (spec == "all" || spec.empty()) {
    std::vector<size_t> all(n);
    for (size_t i = 0; i < n; ++i) all[i] = i;
    return all;
  }
  size_t count = 0;
  if (parse_size(spec, count)) {
    require(count > 0, "a bare number is a view count (the first N views), and 0 views fuse nothing", where,
            "use all, a count N >= 1, or 0-0 for the view with index 0 alone");
    require(count <= n, "asked for " + std::to_string(count) + " views but the input has " + std::to_string(n),
            where, "use all or a smaller count");
    std::vector<size_t> first(count);
    for (size_t i = 0; i < count; ++i) first[i] = i;
    return first;
  }
  std::vector<size_t> selected;
  size_t start = 0;
  while (start <= spec.size()) {
    const size_t comma = spec.find(',', start);
    const std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    start = comma == std::string::npos ? spec.size() + 1 : comma + 1;
    if (item.empty()) continue;
    size_t a = 0, b = 0;
    const size_t dash = item.find('-');
    if (parse_size(item, a)) {
      require(a < n, "view index " + item + " is out of range (the input has " + std::to_string(n) + " views)",
              where, "indices start at 0");
      selected.push_back(a);
    } else if (dash != std::string::npos && parse_size(item.substr(0, dash), a) &&
               parse_size(item.substr(dash + 1), b)) {
      require(a <= b && b < n, "view range " + item + " is empty or out of range (the input has " +
                                   std::to_string(n) + " views)", where, "write ranges as FIRST-LAST with FIRST <= LAST");
      for (size_t i = a; i <= b; ++i) selected.push_back(i);
    } else {
      const auto it = std::find(names.begin(), names.end(), item);
      require(it != names.end(), "no view named '" + item + "'", where,
              "use all, a count, indices (0,3,10-19) or names as listed by binfuse info");
      selected.push_back(static_cast<size_t>(it - names.begin()));
    }
  }
  require(!selected.empty(), "no view selected", where, "use all, a count or a list");
  // A view listed twice would be fused (or evaluated) twice (docs/reliability.md, F11).
  std::vector<bool> seen(n, false);
  for (const size_t i : selected) {
    const std::string name = names[i].empty() ? "index " + std::to_string(i) : "'" + names[i] + "' (index " + std::to_string(i) + ")";
    require(!seen[i], "view " + name + " is selected twice", where, "list each view once");
    seen[i] = true;
  }
  return selected;
}

std::vector<size_t> select_views(const std::string& spec, const RobiScene& scene, const std::string& where) {
  std::vector<std::string> names;
  names.reserve(scene.views.size());
  for (const auto& v : scene.views) names.push_back(v.name);
  return select_views(spec, names, where);
}

std::vector<size_t> select_views(const std::string& spec, size_t view_count, const std::string& where) {
  // Empty names match no item: an empty item is skipped before the name lookup.
  return select_views(spec, std::vector<std::string>(view_count), where);
}

size_t parse_view_count(const std::string& spec, const std::string& where) {
  if (spec == "all") return 0;
  size_t count = 0;
  require(parse_size(spec, count) && count >= 1, "views must be 'all' or a positive number, got '" + spec + "'", where,
          "use all or for example 12");
  return count;
}

}  // namespace binfuse::io
