// A selection of views by a spec: "all", a count "N" (the first N views), or a list of indices,
// ranges and view names ("0,3,10-19,view_42"); the --views of fuse, eval and uncertainty. And a bare
// view count ("all" or N; the --views of simulate).
#pragma once

#include <string>
#include <vector>

namespace binfuse::io {

struct RobiScene;

// The indices of the selected views, in the order given. names: the views of the input in order.
// Throws binfuse::Error naming `where` (the CLI: "--views <spec>") on nonsense, and when a view is
// selected twice ("0,0", "0-2,1", "view_0,0").
std::vector<size_t> select_views(const std::string& spec, const std::vector<std::string>& names,
                                 const std::string& where);
// The same over a ROBI scene's views (names as in Ensenso/list.txt).
std::vector<size_t> select_views(const std::string& spec, const RobiScene& scene, const std::string& where);
// The same over view_count unnamed views (a frame sequence): all, a count, indices and ranges.
std::vector<size_t> select_views(const std::string& spec, size_t view_count, const std::string& where);

// A number of views without a selection ("all", or a count N >= 1 such as the simulator's N views
// spread over the dome): 0 for "all", else N. Throws binfuse::Error naming `where` for anything else.
size_t parse_view_count(const std::string& spec, const std::string& where);

}  // namespace binfuse::io
