#include "binfuse/stereo/pair_confidence.h"

#include "binfuse/core/error.h"
#include "binfuse/io/depth_png.h"
#include "binfuse/io/rig_files.h"
#include "binfuse/stereo/confidence_figure.h"
#include "binfuse/stereo/inlier_model.h"

namespace binfuse::stereo {

PairConfidence pair_confidence(const PairConfidenceRequest& r) {
  require(!r.evaluate || !r.files.gt_depth.empty() || !r.files.gt_disparity.empty(),
          "the evaluation needs ground truth", "files.gt_depth / files.gt_disparity", "give a ground-truth depth or disparity map");
  const GrayImage left = io::read_gray_image(r.left), right = io::read_gray_image(r.right);
  PairShiftFiles files = r.files;
  if (!files.rig && !r.camera.empty() && (!files.depth.empty() || !files.gt_depth.empty()))
    files.rig = io::read_rig(r.camera, r.right_camera);
  PairConfidence out;
  out.shifts = read_pair_shifts(left, right, files, r.config.shift_margin_px);
  std::optional<InlierModel> model;
  if (!r.model.empty()) model = r.model == "builtin" ? InlierModel::builtin_default() : InlierModel::load(r.model);
  if (r.cost_curve_pixel)
    out.cost_curve = pixel_cost_curve(left, right, out.shifts.assigned, out.shifts.range, r.cost_curve_pixel->x,
                                      r.cost_curve_pixel->y, r.config);
  ConfidenceConfig config = r.config;
  config.left_right_baseline = r.evaluate;  // the evaluation compares C with the left-right baseline
  out.maps = compute_confidence(left, right, out.shifts.assigned, out.shifts.range, config);
  if (model) out.probability = model->probability_map(out.maps.confidence);
  if (r.evaluate) out.evaluation = evaluate_confidence_maps(out.maps, out.shifts.assigned, out.shifts.truth, {});
  if (r.figure) {
    const FloatImage error =
        out.shifts.truth.empty() ? FloatImage() : shift_error(out.shifts.assigned, out.shifts.truth);
    out.figure = render_confidence_figure(out.shifts.assigned, out.maps.confidence, error);
  }
  return out;
}

}  // namespace binfuse::stereo
