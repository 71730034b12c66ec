// binfuse::Error: the one exception type thrown at the library's boundaries (files, user
// parameters, shapes). Its message names what went wrong, where (file or parameter) and how to fix
// it, so that the CLI can print it as is (DESIGN.md, "Errors").
#pragma once

#include <stdexcept>
#include <string>

namespace binfuse {

class Error : public std::runtime_error {
 public:
  // what: the problem; where: the file or parameter concerned; fix: what the user should do.
  Error(const std::string& what, const std::string& where, const std::string& fix);

  const std::string& problem() const noexcept { return problem_; }
  const std::string& where() const noexcept { return where_; }
  const std::string& fix() const noexcept { return fix_; }

 private:
  std::string problem_;
  std::string where_;
  std::string fix_;
};

// Throws Error(what, where, fix) unless condition holds.
inline void require(bool condition, const std::string& what, const std::string& where,
                    const std::string& fix) {
  if (!condition) throw Error(what, where, fix);
}

}  // namespace binfuse
