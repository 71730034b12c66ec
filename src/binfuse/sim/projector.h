// The active-stereo dot projector (SPEC §11 "Projector"): a pseudo-random dot pattern projected
// from between the cameras, light falling off with distance squared. The pattern is defined in the
// projector's angular coordinates, so it lands on the scene like a slide; each dot is a Gaussian
// spot, pre-filtered by the camera pixel's footprint (analytic anti-aliasing: a pixel integrates
// the pattern over its area instead of point-sampling it).
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace binfuse::sim {

struct ProjectorConfig {
  // Pattern cell (one possible dot) in pixels of the rendered image at 450 mm; SPEC §11: about 2.5.
  // The cell follows the image scale so that scaled runs keep the matcher's texture statistics.
  double dot_cell_px = 2.5;
  double dot_density = 0.5;          // probability that a cell holds a dot, (0, 1]
  double dot_radius_cells = 0.28;    // Gaussian sigma of a dot, in cells
  double background_level = 0.04;    // light between dots relative to a dot centre
  double reference_distance_mm = 450.0;  // irradiance 1 at normal incidence here (dot centre)
  double ambient = 0.03;             // room light (from above), relative to the projector at 450 mm
  uint64_t seed = 0x0D075EEDull;     // the pattern (fixed per projector, like the real one)

  void validate() const;
};

// Dot pattern in projector angles. Constructed for a rendered image with focal length fx (pixels).
class DotPattern {
 public:
  DotPattern(const ProjectorConfig& config, double fx_px);
  // Pattern value in [0, 1] at projector-frame point p (z > 0), blurred by a footprint of
  // `footprint_rad` (standard deviation, radians) around the ray.
  double value(const Eigen::Vector3d& p_projector, double footprint_rad) const;
  double cell_rad() const { return cell_; }

 private:
  ProjectorConfig config_;
  double cell_;   // cell size, radians
  double sigma_;  // dot sigma, radians
};

}  // namespace binfuse::sim
