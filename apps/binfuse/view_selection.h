// Parses --views: "all", a count "N" (the first N views), or a list of indices, ranges and view
// names ("0,3,10-19,view_42").
#pragma once

#include <string>
#include <vector>

namespace binfuse::cli {

// names: the views of the input in order. Throws binfuse::Error naming --views on nonsense.
std::vector<size_t> select_views(const std::string& spec, const std::vector<std::string>& names);

}  // namespace binfuse::cli
