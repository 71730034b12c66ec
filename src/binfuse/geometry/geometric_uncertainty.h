// Geometric uncertainty sigma_p (SPEC §5, paper §III-B, eq. 14): how far each 3D point of a view is
// from the local quadric surface of its N nearest neighbours.
//
// For point p with neighbours N(p) (its N nearest points in 3D, p itself included, as a kNN query
// returns it): fit the local surface (local_surface.h), eps_i = n_i - f(u_i, v_i) for every
// neighbour and eps_p for p, then
//   "centered" (default): sigma_p^2 = mean_i (eps_i - eps_p)^2
//   "paper"   (eq. 14 as printed): sigma_p^2 = mean_i eps_i^2 - eps_p^2, negative values clamped to
//                                 0 and counted (stats.negative_clamped)
// and sigma_p = max(sqrt(sigma_p^2), sigma_min_mm).
// Because least-squares residuals with a constant term sum to zero over the fitted points,
// "centered" equals mean_i eps_i^2 + eps_p^2 and "paper" equals mean_i eps_i^2 - eps_p^2: the
// printed form subtracts exactly what the centered form adds, so a point far from the surface of
// otherwise smooth neighbours (an outlier) gets a *small* sigma in the paper form.
//
// Output: a float image aligned with the depth map, sigma in mm, 0 where there is no depth or no
// estimate (never NaN). Rows run in parallel (oneTBB); every pixel is computed independently from
// the same inputs, so the result is identical for any thread count.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "binfuse/core/camera.h"
#include "binfuse/core/image.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/geometry/local_surface.h"
#include "binfuse/geometry/neighbourhood_fit.h"

namespace binfuse::geometry {

enum class SigmaForm : uint8_t { centered, paper };
std::string to_string(SigmaForm);
// "centered" or "paper"; throws binfuse::Error naming `where` otherwise.
SigmaForm sigma_form_from_string(const std::string& name, const std::string& where);

// Direction in which sigma is expressed (a choice the paper leaves open).
//  normal (default, SPEC §5 as written): along the local surface normal n, as eps is measured.
//  depth: along the camera's z axis, the direction of the projective SDF F = Z(u) - z_v of SPEC
//         §6/§7: a surface offset delta along n moves the depth seen along the ray r by
//         delta |r_z| / |n . r| (r the unit ray from the viewpoint), so
//         sigma_depth = sigma_normal |r_z| / max(|n . r|, cos(max_incidence_deg)).
enum class SigmaDirection : uint8_t { normal, depth };
std::string to_string(SigmaDirection);
SigmaDirection sigma_direction_from_string(const std::string& name, const std::string& where);

struct GeometricUncertaintyConfig {
  int neighbours = 24;                    // N, the point itself included; >= 7 (6 coefficients + 1)
  SigmaForm form = SigmaForm::centered;   // "centered" (default) or "paper" (eq. 14 as printed)
  // Floor of sigma (mm). 0.05 mm: about 1/40 px of disparity at the Ensenso's 450 mm working
  // distance (dz = z^2 / (f B) dd), finer than any SGM matcher resolves.
  double sigma_min_mm = 0.05;
  SigmaDirection direction = SigmaDirection::normal;
  // depth direction only: incidence angles beyond this (degrees) count as this, so that grazing
  // views (the real sensor fails below ~30 degrees of elevation, SPEC §11) do not blow sigma up
  // without bound (factor <= 1 / cos(80 deg) = 5.8).
  double max_incidence_deg = 80.0;
  int initial_window_radius_px = 3;       // organised kNN: first window 7 x 7 (knn.h)
  int max_window_radius_px = 32;          // organised kNN: largest window 65 x 65
  // Throws binfuse::Error naming `where`.<field> for N < 7, sigma_min_mm <= 0, bad radii,
  // max_incidence_deg outside [0, 89], or N above the largest window's (2 max_window_radius_px
  // + 1)^2 pixels (no point could get a sigma).
  void validate(const std::string& where) const;
  // The most neighbours a point of a width x height depth image can have: the pixels of the
  // largest window that fit in the image. Needs valid radii (validate).
  size_t max_supported_neighbours(int width, int height) const;
  // validate, and N at most max_supported_neighbours(width, height), else binfuse::Error naming
  // `where`.neighbours and the image size (no point of such an image could get a sigma).
  void validate_for_image(int width, int height, const std::string& where) const;
};

struct GeometricUncertaintyStats {
  size_t points = 0;               // valid depth pixels (or input points)
  size_t estimated = 0;            // points with a sigma
  size_t too_few_neighbours = 0;   // fewer than N valid points within the largest window
  size_t degenerate = 0;           // collinear / coincident neighbourhood
  size_t ill_conditioned = 0;      // quadric guard failed
  size_t window_limited = 0;       // estimated, but kNN exact only within the largest window
  size_t negative_clamped = 0;     // "paper" form: sigma^2 < 0 clamped to 0
  size_t floored = 0;              // sigma raised to sigma_min_mm
};

// The computation for one point: p and its neighbours (p included among them).
struct PointUncertainty {
  SurfaceFitStatus status = SurfaceFitStatus::too_few_points;
  double offset_mm = 0.0;     // eps_p
  double variance_mm2 = 0.0;  // sigma_p^2 of the chosen form, along n, before clamping and flooring
  double incidence_cosine = 1.0;  // |n . r|, r the unit ray from the viewpoint to p
  float sigma_mm = 0.0f;      // final sigma (0 when status != ok)
  bool clamped = false;       // paper form: variance was negative
  bool floored = false;
};
// When offsets_scratch holds at least neighbours.size() entries it receives the eps_i; it may be
// empty (sigma needs only their sums).
// The floor applies last, in the chosen direction.
PointUncertainty point_uncertainty(const Eigen::Vector3d& p,
                                   std::span<const Eigen::Vector3d> neighbours,
                                   const Eigen::Vector3d& viewpoint, SigmaForm form,
                                   double sigma_min_mm, std::span<double> offsets_scratch,
                                   SigmaDirection direction = SigmaDirection::normal,
                                   double max_incidence_deg = 80.0);

// The same for neighbours given relative to p in structure-of-arrays form (the depth-map path;
// neighbourhood_fit.h): identical up to the order of the floating-point sums.
PointUncertainty point_uncertainty(const Eigen::Vector3d& p, const NeighbourhoodSoA& neighbours,
                                   const Eigen::Vector3d& viewpoint, SigmaForm form,
                                   double sigma_min_mm,
                                   SigmaDirection direction = SigmaDirection::normal,
                                   double max_incidence_deg = 80.0);

struct GeometricUncertaintyResult {
  FloatImage sigma_mm;   // aligned with the depth map; 0 = invalid
  FloatImage offset_mm;  // eps_p (signed, > 0 towards the camera); 0 where sigma is invalid
  GeometricUncertaintyStats stats;
};

// Depth map path: organised window kNN. Throws binfuse::Error for a bad config or a depth map
// whose size differs from the camera's.
GeometricUncertaintyResult geometric_uncertainty(const DepthImage& depth_mm, const Camera& camera,
                                                 const GeometricUncertaintyConfig& config = {});
GeometricUncertaintyResult geometric_uncertainty(const OrganisedCloud& cloud,
                                                 const GeometricUncertaintyConfig& config = {});

// Unorganised path (k-d tree): one sigma per point, 0 = invalid; n oriented towards viewpoint.
struct PointCloudUncertainty {
  std::vector<float> sigma_mm;
  std::vector<float> offset_mm;
  GeometricUncertaintyStats stats;
};
PointCloudUncertainty geometric_uncertainty(std::span<const Eigen::Vector3f> points,
                                            const Eigen::Vector3d& viewpoint,
                                            const GeometricUncertaintyConfig& config = {});

}  // namespace binfuse::geometry
