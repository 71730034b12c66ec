#include "binfuse/core/hash.h"
#include "binfuse/sim/generator.h"

#include <spdlog/spdlog.h>

#include <chrono>

#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/sim/sim_writer.h"
#include "binfuse/sim/simulated_view.h"

namespace binfuse::sim {

namespace {

nlohmann::json material_json(const Material& m) {
  return {{"name", m.name}, {"class", to_string(m.material_class)}, {"albedo", m.albedo},
          {"specular_weight", m.specular_weight}, {"roughness", m.roughness},
          {"mirror_weight", m.mirror_weight}};
}

SceneSummary simulate_scene(const SimulationConfig& c, const PartModel& part, int scene_number,
                            int& done, int total, const Progress& progress) {
  const auto start = std::chrono::steady_clock::now();
  const uint64_t scene_seed = splitmix64(c.seed ^ splitmix64(static_cast<uint64_t>(scene_number)));
  io::RobiWriter writer(c.out_dir, part.name, scene_number, c.overwrite);

  SimScene scene;
  scene.parts.push_back(part);
  PileConfig pile;
  pile.bin = c.bin;
  pile.seed = scene_seed;
  pile.num_parts = c.num_parts;
  const PileResult pr = drop_pile(scene, 0, pile);
  scene.objects = pr.objects;
  const RayScene rays(scene);

  DomeConfig dome = c.bin == "full" ? DomeConfig::full_bin() : DomeConfig::low_bin();
  dome.seed = scene_seed;
  if (c.pose_noise) dome.pose_noise_translation_mm = 0.15, dome.pose_noise_rotation_deg = 0.02;
  std::vector<DomeView> views = make_dome(dome);
  if (c.views > 0) views = select_views(views, c.views);

  const StereoRig rig = StereoRig::ensenso_default().scaled(c.scale);
  writer.write_cameras(rig);
  std::map<std::string, Pose> objects;
  for (size_t k = 0; k < scene.objects.size(); ++k)
    objects[io::object_name(static_cast<int>(k + 1))] = scene.objects[k].T_world_object;
  writer.write_objects(objects);

  RealismReport realism;
  nlohmann::json visibility, view_list = nlohmann::json::array();
  for (size_t i = 0; i < views.size(); ++i) {
    const DomeView& v = views[i];
    if (progress) progress(done, total, fmt::format("Scene_{} {}", scene_number, v.name));
    const SimulatedView sv = simulate_view(rays, rig, v.T_world_camera, scene.bin, c.render, c.matcher,
                                           splitmix64(scene_seed ^ splitmix64(i + 1)));
    const ViewImages& img = sv.images;
    const ShiftRange& range = sv.range;
    const DepthImage& raw = sv.raw_depth;
    const DepthImage& sprayed = sv.sprayed_depth;
    const Pose right_recorded = right_camera_pose(rig, v.T_world_camera_recorded);
    writer.write_view(v.name, v.T_world_camera_recorded, right_recorded, raw, img.pattern_left,
                      img.pattern_right, img.stereo_left, img.stereo_right);
    if (!sprayed.empty()) writer.write_gt_depth(v.name, v.T_world_camera_recorded, sprayed);
    write_sim_view(writer.scene_dir(), v.name, img.exact_depth, img.labels, img.material_ids, rig.depth_unit_mm);
    if (c.previews)
      write_preview(writer.scene_dir() / "Sim" / "Preview" / ("PREVIEW_" + v.name + ".png"), img.pattern_left,
                    raw, img.exact_depth, img.labels);
    const Visibility& vis = sv.visibility;
    nlohmann::json vj = nlohmann::json::object();
    for (int k = 1; k <= rays.num_objects(); ++k)
      vj[io::object_name(k)] = {{"projected_px", vis.projected_px[static_cast<size_t>(k)]},
                                           {"visible_px", vis.visible_px[static_cast<size_t>(k)]},
                                           {"visib_fract", vis.fraction(k)}};
    visibility[v.name] = vj;
    realism.add_view(raw, sprayed, img.exact_depth, img.labels, img.material_ids, rays.materials(),
                     sv.right_visible);
    view_list.push_back({{"name", v.name}, {"top_centre", v.top_centre}, {"elevation_deg", v.elevation_deg},
                         {"azimuth_deg", v.azimuth_deg}, {"distance_mm", v.distance_mm},
                         {"T_world_left_true", io::pose_to_json(v.T_world_camera)},
                         {"T_world_left_recorded", io::pose_to_json(v.T_world_camera_recorded)},
                         {"shift_range", {range.min_shift, range.max_shift}}});
    ++done;
  }

  // Object model (ROBI: <root>/Object_models/<Object>.stl) and the bin mesh for exact surfaces.
  write_stl(c.out_dir / "Object_models" / (part.name + ".stl"), part.mesh);
  write_stl(writer.scene_dir() / "Sim" / "bin.stl", make_bin_mesh(scene.bin));
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : rays.materials()) materials.push_back(material_json(m));
  nlohmann::json part_json = {{"name", part.name}, {"diameter_mm", part.diameter_mm},
                              {"symmetry", to_string(part.symmetry)}, {"uses_add_s", part.uses_add_s()},
                              {"category", to_string(part.category)}, {"closed_mesh", part.closed}};
  nlohmann::json scene_json = {
      {"generator", "binfuse simulate"}, {"seed", c.seed}, {"scene_seed", scene_seed},
      {"object", part.name}, {"part", part_json}, {"bin", c.bin},
      {"bin_inner_mm", {scene.bin.inner_length_mm, scene.bin.inner_width_mm, scene.bin.inner_height_mm}},
      {"bin_wall_mm", scene.bin.wall_mm}, {"scale", c.scale}, {"parts_dropped", pr.dropped},
      {"parts_in_bin", scene.objects.size()}, {"pile_at_rest", pr.at_rest},
      {"pile_simulated_s", pr.simulated_s}, {"pile_last_motion_mm", pr.last_motion_mm},
      {"pile_last_turn_deg", pr.last_turn_deg}, {"materials", materials}, {"views", view_list},
      {"top_centre_view", views.front().top_centre ? views.front().name : std::string()},
      {"pose_noise", c.pose_noise},
      {"mask_encoding", "MASK png: k = Object_k, 0 = bin / table / nothing"},
      {"material_encoding", "MATERIAL png: 0 = nothing, 1 + index into materials"}};
  write_sim_json(writer.scene_dir(), "scene.json", scene_json);
  write_sim_json(writer.scene_dir(), "visibility.json", visibility);
  SceneSummary s;
  s.realism = realism.to_json();
  write_sim_json(writer.scene_dir(), "realism.json", s.realism);
  writer.finish();  // publishes the scene folder whole (io::RobiWriter): a killed run leaves the old one

  s.scene = scene_number;
  s.scene_dir = writer.scene_dir();
  s.objects = static_cast<int>(scene.objects.size());
  s.views = static_cast<int>(views.size());
  s.at_rest = pr.at_rest;
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return s;
}

}  // namespace

void SimulationConfig::validate() const {
  require(!out_dir.empty(), "no output folder given", "out_dir", "pass --out DIR");
  require(std::isfinite(scale) && scale > 0.0 && scale <= 1.0, "image scale must be in (0, 1]",
          "scale", "use 1, 0.5 or 0.25");
  require(scenes >= 1, "the number of scenes must be at least 1", "scenes", "use 1 or more");
  require(first_scene >= 0, "the first scene number must be >= 0", "first_scene", "use 1");
  require(views >= 0, "the number of views must be positive (or all)", "views", "use all or N >= 1");
  require(bin == "full" || bin == "low", "unknown bin type '" + bin + "'", "bin", "use full or low");
  require(num_parts >= 0, "the number of parts must be >= 0", "num_parts", "use 0 for the default");
  render.validate();
  matcher.validate();
}

PartModel make_configured_part(const SimulationConfig& c) {
  if (!c.model_file.empty())
    return load_part_model(c.model_file, material_preset(c.material.empty() ? "zinc" : c.material));
  PartModel part = make_part(c.object);
  if (!c.material.empty()) {
    const Material m = material_preset(c.material);
    for (Material& pm : part.materials) pm = m;
  }
  return part;
}

std::vector<SceneSummary> simulate(const SimulationConfig& c, const Progress& progress) {
  c.validate();
  const PartModel part = make_configured_part(c);
  part.validate();
  check_num_parts(c.num_parts, part);  // before a scene folder is made (F11)
  // Refuse before any work when a scene already exists (RobiWriter checks it too, per scene).
  if (!c.overwrite)
    for (int n = c.first_scene; n < c.first_scene + c.scenes; ++n) {
      const auto dir = c.out_dir / part.name / ("Scene_" + std::to_string(n));
      require(!std::filesystem::exists(dir) || std::filesystem::is_empty(dir),
              "the output folder already holds this scene", dir.string(),
              "choose another --out or pass --overwrite");
    }
  const DomeConfig dome = c.bin == "full" ? DomeConfig::full_bin() : DomeConfig::low_bin();
  const int per_scene = c.views > 0 ? std::min(c.views, dome.num_views) : dome.num_views;
  const int total = per_scene * c.scenes;
  int done = 0;
  std::vector<SceneSummary> out;
  for (int n = c.first_scene; n < c.first_scene + c.scenes; ++n) {
    out.push_back(simulate_scene(c, part, n, done, total, progress));
    spdlog::info("Scene_{}: {} parts, {} views, {:.1f} s", n, out.back().objects, out.back().views,
                 out.back().seconds);
  }
  if (progress) progress(done, total, "done");
  return out;
}

}  // namespace binfuse::sim
