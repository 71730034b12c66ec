#include "confidence_flags.h"

namespace binfuse::cli {

void add_confidence_flags(CLI::App& sub, stereo::ConfidenceConfig& config) {
  sub.add_option("--window", config.window_size_px, "NCC window side, px (odd)")->capture_default_str();
  sub.add_option("--sigma", config.mlm_sigma, "MLM sigma in cost units (c = 1 - NCC)")->capture_default_str();
  sub.add_option("--shift-margin", config.shift_margin_px,
                 "shifts searched beyond the assigned shifts' range, px")->capture_default_str();
}

std::map<std::string, std::string> confidence_field_flags(std::map<std::string, std::string> more) {
  more.insert({{"window_size_px", "--window"}, {"mlm_sigma", "--sigma"}, {"shift_margin_px", "--shift-margin"}});
  return more;
}

}  // namespace binfuse::cli
