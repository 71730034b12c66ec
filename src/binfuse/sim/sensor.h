// The camera sensor (SPEC §11 "Sensor"): exposure, optional optical blur, shot noise (Gaussian
// approximation of Poisson photon noise), read noise, 8-bit quantisation with saturation. Noise is
// drawn from a counter-based hash of (seed, image, pixel), so images are identical for any thread
// count and reproducible from the seed.
#pragma once

#include <cstdint>

#include "binfuse/core/image.h"

namespace binfuse::sim {

struct SensorConfig {
  double exposure_dn = 230.0;        // grey value of a white Lambertian dot centre at 450 mm
  double ambient_exposure_gain = 15.0;  // longer exposure of the projector-off images (Stereo/)
  double full_well_electrons = 6000.0;  // electrons at grey value 255 (shot noise)
  double read_noise_dn = 0.8;        // standard deviation, grey values
  double blur_sigma_px = 0.35;       // optical blur, pixels of the rendered image (0 = off)

  void validate() const;
};

// Turns radiance (units: grey value / exposure_dn) into an 8-bit image with noise.
// `stream` distinguishes the images rendered from one seed (left, right, projector off, ...).
GrayImage expose(const FloatImage& radiance, const SensorConfig& config, double gain,
                 uint64_t seed, uint64_t stream);

}  // namespace binfuse::sim
