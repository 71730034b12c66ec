#include "binfuse/core/error.h"

namespace binfuse {
namespace {
std::string compose(const std::string& what, const std::string& where, const std::string& fix) {
  std::string message = where.empty() ? what : where + ": " + what;
  if (!fix.empty()) message += " (" + fix + ")";
  return message;
}
}  // namespace

Error::Error(const std::string& what, const std::string& where, const std::string& fix)
    : std::runtime_error(compose(what, where, fix)), problem_(what), where_(where), fix_(fix) {}

}  // namespace binfuse
