// Comma-separated number lists given on the command line (--roi-mm x0,y0,z0,x1,y1,z1,
// --crop ..., --viewpoint x,y,z, --snapshots 10,30,88, --checkpoints 1,2,4): one parser, one set
// of messages. Errors (binfuse::Error) name the flag and the list as given, and carry `fix`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace binfuse::io {

// The numbers of `spec` (std::stod, each item in full: "1.5e2" yes, "1x" or "" no). With
// expected_count > 0 the list must hold exactly that many.
std::vector<double> parse_numbers(const std::string& spec, size_t expected_count, const std::string& flag,
                                  const std::string& fix);

// Whole view counts (decimal digits only); with `positive`, 0 is refused too.
std::vector<size_t> parse_counts(const std::string& spec, bool positive, const std::string& flag,
                                 const std::string& fix);

}  // namespace binfuse::io
