// Image aliases (cv::Mat_, the lingua franca of C++ vision code) and depth validity.
// A depth image holds millimetres along the optical axis as float32; 0 or a non-finite value means
// "no depth".
#pragma once

#include <cmath>
#include <opencv2/core.hpp>

namespace binfuse {

using DepthImage = cv::Mat_<float>;   // mm, 0 / NaN = invalid
using FloatImage = cv::Mat_<float>;   // sigma (mm), confidence, inlier probability, ...
using GrayImage = cv::Mat_<uint8_t>;  // 8-bit stereo images
using LabelImage = cv::Mat_<int32_t>; // object ids, -1 / 0 = background

inline bool is_valid_depth(float z) { return std::isfinite(z) && z > 0.0f; }

}  // namespace binfuse
