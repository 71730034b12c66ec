#include "binfuse/core/camera.h"

#include <cmath>

#include "binfuse/core/error.h"

namespace binfuse {

Camera Camera::scaled(double s) const {
  require(s > 0.0 && std::isfinite(s), "image scale must be a positive number", "scale",
          "use for example 1, 0.5 or 0.25");
  Camera c = *this;
  c.fx = fx * s;
  c.fy = fy * s;
  // Pixel centres sit at integer coordinates, so the principal point maps as (c + 0.5) s - 0.5.
  c.cx = (cx + 0.5) * s - 0.5;
  c.cy = (cy + 0.5) * s - 0.5;
  c.width = static_cast<int>(std::lround(width * s));
  c.height = static_cast<int>(std::lround(height * s));
  c.scaling = scaling * s;
  return c;
}

void Camera::validate(const std::string& where) const {
  const bool finite = std::isfinite(fx) && std::isfinite(fy) && std::isfinite(cx) &&
                      std::isfinite(cy) && std::isfinite(scaling);
  require(finite, "camera intrinsics contain a non-finite value", where,
          "check fx, fy, cx, cy and scaling in the camera file");
  require(fx > 0.0 && fy > 0.0, "focal lengths fx, fy must be positive", where,
          "check fx and fy in the camera file");
  require(width > 0 && height > 0, "image width and height must be positive", where,
          "check width and height in the camera file");
}

bool operator==(const Camera& a, const Camera& b) {
  return a.fx == b.fx && a.fy == b.fy && a.cx == b.cx && a.cy == b.cy && a.width == b.width &&
         a.height == b.height && a.scaling == b.scaling;
}

}  // namespace binfuse
