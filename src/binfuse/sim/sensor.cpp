#include "binfuse/core/hash.h"
#include "binfuse/sim/sensor.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <opencv2/imgproc.hpp>

#include "binfuse/core/error.h"
#include "binfuse/sim/image_pool.h"

namespace binfuse::sim {

namespace {

// Standard normal sample from two hashed uniforms (Box-Muller).
double gaussian(uint64_t key) {
  const uint64_t h1 = splitmix64(key), h2 = splitmix64(h1 ^ 0xA5A5A5A5A5A5A5A5ull);
  const double u1 = (static_cast<double>(h1 >> 11) + 0.5) * 0x1.0p-53;
  const double u2 = static_cast<double>(h2 >> 11) * 0x1.0p-53;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

}  // namespace

void SensorConfig::validate() const {
  require(exposure_dn > 0.0 && ambient_exposure_gain > 0.0, "exposure must be positive",
          "exposure_dn", "use for example 230");
  require(full_well_electrons > 0.0, "full well must be positive", "full_well_electrons",
          "use for example 6000");
  require(read_noise_dn >= 0.0 && blur_sigma_px >= 0.0, "noise and blur must be >= 0",
          "read_noise_dn / blur_sigma_px", "use 0 to switch them off");
}

GrayImage expose(const FloatImage& radiance, const SensorConfig& config, double gain,
                 uint64_t seed, uint64_t stream) {
  config.validate();
  // Both images from the pool (image_pool.h): no page faults in the next view.
  FloatImage signal;
  if (config.blur_sigma_px >= 0.1) {
    signal = pooled_image<float>(radiance.rows, radiance.cols);
    cv::GaussianBlur(radiance, signal, cv::Size(0, 0), config.blur_sigma_px);
  } else {
    signal = radiance;
  }
  GrayImage out = pooled_image<uint8_t>(radiance.rows, radiance.cols);
  const double electrons_per_dn = config.full_well_electrons / 255.0;
  const double read_variance = config.read_noise_dn * config.read_noise_dn;
  const uint64_t base = splitmix64(seed ^ splitmix64(stream + 1));
  tbb::parallel_for(0, radiance.rows, [&](int y) {
    const float* in = signal[y];
    uint8_t* o = out[y];
    for (int x = 0; x < radiance.cols; ++x) {
      const double dn = std::max(0.0, static_cast<double>(in[x]) * config.exposure_dn * gain);
      const auto pixel = (static_cast<uint64_t>(y) << 20) | static_cast<uint64_t>(x);
      // Shot and read noise add in variance: sqrt(dn / e + read^2) (std::hypot of the two sigmas
      // gives the same up to the last bit and took a quarter of the sensor's time).
      const double sigma = std::sqrt(dn / electrons_per_dn + read_variance);
      const double noisy = dn + sigma * gaussian(base ^ splitmix64(pixel));
      o[x] = static_cast<uint8_t>(std::clamp(std::lround(noisy), 0l, 255l));
    }
  });
  return out;
}

}  // namespace binfuse::sim
