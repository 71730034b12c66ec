#include "binfuse/sim/pile.h"

#include <btBulletDynamicsCommon.h>
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "binfuse/core/error.h"
#include "binfuse/sim/mesh_builder.h"

namespace binfuse::sim {

namespace {

// Bullet works best with bodies of 0.05-10 units and its internal contact thresholds are tuned
// for that: one unit is 2.5 mm here.
constexpr double kUnitMm = 2.5;
constexpr double kGravityUnits = 9810.0 / kUnitMm;

btVector3 to_bt(const Eigen::Vector3d& p_mm) {
  return {static_cast<btScalar>(p_mm.x() / kUnitMm), static_cast<btScalar>(p_mm.y() / kUnitMm),
          static_cast<btScalar>(p_mm.z() / kUnitMm)};
}

Pose from_bt(const btTransform& t) {
  Pose p = Pose::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p.linear()(r, c) = b[r][c];
  const btVector3& o = t.getOrigin();
  p.translation() = Eigen::Vector3d(o.x(), o.y(), o.z()) * kUnitMm;
  return pose_from_matrix(p.matrix(), "bullet pose", RigidityCheck{1e-3});
}

btTransform to_bt(const Pose& p) {
  btMatrix3x3 basis;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) basis[r][c] = static_cast<btScalar>(p.linear()(r, c));
  return btTransform(basis, to_bt(Eigen::Vector3d(p.translation())));
}

// Volume centroid of a closed mesh (divergence theorem); the vertex mean for open meshes.
Eigen::Vector3d centroid(const Mesh& mesh) {
  double volume = 0.0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Triangle& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]].cast<double>(), b = mesh.vertices[t[1]].cast<double>(),
                          d = mesh.vertices[t[2]].cast<double>();
    const double v = a.dot(b.cross(d)) / 6.0;
    volume += v;
    c += v * (a + b + d) / 4.0;
  }
  if (std::abs(volume) > 1e-6) return c / volume;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& v : mesh.vertices) mean += v.cast<double>();
  return mesh.vertices.empty() ? mean : Eigen::Vector3d(mean / static_cast<double>(mesh.vertices.size()));
}

Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  // Uniform on SO(3): a normalised 4D Gaussian (drawn by hand so the sequence is portable).
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = u(rng), u3 = u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1), t1 = 2 * std::numbers::pi * u2,
               t2 = 2 * std::numbers::pi * u3;
  return Eigen::Quaterniond(b * std::cos(t2), a * std::sin(t1), a * std::cos(t1), b * std::sin(t2));
}

// Owns every Bullet object of one simulation (Bullet does not own shapes or bodies).
struct World {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMotionState>> motion_states;
  std::vector<std::unique_ptr<btRigidBody>> bodies;

  ~World() {
    for (auto& b : bodies) world.removeRigidBody(b.get());
  }

  btRigidBody* add(btCollisionShape* shape, double mass, const btTransform& pose, const PileConfig& c) {
    btVector3 inertia(0, 0, 0);
    if (mass > 0) shape->calculateLocalInertia(static_cast<btScalar>(mass), inertia);
    motion_states.push_back(std::make_unique<btDefaultMotionState>(pose));
    btRigidBody::btRigidBodyConstructionInfo info(static_cast<btScalar>(mass), motion_states.back().get(),
                                                  shape, inertia);
    // Bullet combines the two bodies' coefficients of a contact as a product (friction) and as
    // rolling_a * friction_b + rolling_b * friction_a (rolling, spinning), so each body carries
    // sqrt(friction): a contact then has the configured Coulomb coefficient, not its square.
    const double per_body = std::sqrt(c.friction);
    info.m_friction = static_cast<btScalar>(per_body);
    // Rolling and spinning resistance: without them cylinders (screws, tubes) roll for ever.
    // Per body 0.1 units: a lever arm of 2 x 0.1 x sqrt(0.6) units = 0.4 mm per contact.
    info.m_rollingFriction = static_cast<btScalar>(0.1);
    info.m_spinningFriction = static_cast<btScalar>(0.1);
    info.m_restitution = static_cast<btScalar>(c.restitution);
    bodies.push_back(std::make_unique<btRigidBody>(info));
    btRigidBody* body = bodies.back().get();
    world.addRigidBody(body);
    return body;
  }
};

}  // namespace

void PileConfig::validate() const {
  require(bin == "full" || bin == "low", "unknown bin type '" + bin + "'", "bin", "use full or low");
  require(num_parts >= 0, "number of parts must be >= 0", "num_parts", "use 0 for the default");
  require(time_step_s > 0.0 && time_step_s <= 0.01 && max_time_s > 0.0,
          "time step must be in (0, 0.01] s and the time limit positive", "time_step_s / max_time_s",
          "use 1/300 s and 15 s");
  require(friction >= 0.0 && restitution >= 0.0 && restitution <= 1.0 && density_g_cm3 > 0.0,
          "friction, restitution and density out of range", "pile physics",
          "use friction 0.6, restitution 0.05, density 7.8");
}

int max_num_parts(const PartModel& part) { return kMaxBinLoadFactor * std::max(part.full_bin_count, 1); }

void check_num_parts(int num_parts, const PartModel& part) {
  const int most = max_num_parts(part);
  require(num_parts <= most,
          fmt::format("{} parts of {} do not fit a bin: at most {} ({} times the {} of a full bin)", num_parts,
                      part.name, most, kMaxBinLoadFactor, part.full_bin_count),
          "num_parts",
          fmt::format("use 0 for the default ({} in a full bin, {} in a low bin) or at most {}", part.full_bin_count,
                      part.low_bin_count, most));
}

PileResult drop_pile(const SimScene& scene, int part_index, const PileConfig& c) {
  c.validate();
  scene.bin.validate();
  require(part_index >= 0 && static_cast<size_t>(part_index) < scene.parts.size(),
          "part index out of range", "drop_pile", "add the part to scene.parts first");
  const PartModel& part = scene.parts[static_cast<size_t>(part_index)];
  check_num_parts(c.num_parts, part);
  const BinConfig& bin = scene.bin;
  const bool full = c.bin == "full";
  const int count = c.num_parts > 0 ? c.num_parts : (full ? part.full_bin_count : part.low_bin_count);

  World w;
  w.world.setGravity(btVector3(0, 0, static_cast<btScalar>(-kGravityUnits)));
  // Static friction: with direction caching each contact keeps its two friction directions
  // from step to step (an anchor), instead of taking them from the relative velocity of the
  // step, which contact jitter turns at random: without it stacked hulls creep at about 1 mm/s
  // and piles slip late (issue 3: 6 of 56 full bins not at rest after 15 s). 40 iterations
  // settle long levers (the 130 mm Zigzag) that 20 leave creeping.
  btContactSolverInfo& solver_info = w.world.getSolverInfo();
  solver_info.m_numIterations = 40;
  solver_info.m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS | SOLVER_ENABLE_FRICTION_DIRECTION_CACHING;
  // Static bin: floor and walls as boxes (tall walls keep parts from bouncing out).
  const double L = bin.inner_length_mm, W = bin.inner_width_mm, H = bin.inner_height_mm, t = bin.wall_mm;
  const auto add_box = [&](double sx, double sy, double sz, double x, double y, double z) {
    w.shapes.push_back(std::make_unique<btBoxShape>(to_bt(Eigen::Vector3d(sx / 2, sy / 2, sz / 2))));
    btTransform pose;
    pose.setIdentity();
    pose.setOrigin(to_bt(Eigen::Vector3d(x, y, z)));
    w.add(w.shapes.back().get(), 0.0, pose, c);
  };
  // The physical slabs are thicker than the visible ones (outwards), so fast parts cannot tunnel
  // through them; the inner faces are where the rendered bin has them.
  const double wall_h = H + 400.0;  // invisible extension above the rim while dropping
  const double slab = std::max(t, 50.0);
  add_box(L + 2 * slab, W + 2 * slab, slab, 0, 0, -slab / 2);
  add_box(slab, W + 2 * slab, wall_h, (L + slab) / 2, 0, wall_h / 2);
  add_box(slab, W + 2 * slab, wall_h, -(L + slab) / 2, 0, wall_h / 2);
  add_box(L, slab, wall_h, 0, (W + slab) / 2, wall_h / 2);
  add_box(L, slab, wall_h, 0, -(W + slab) / 2, wall_h / 2);

  // The part's collision shape: compound of convex hulls around its volume centroid.
  const Eigen::Vector3d com = centroid(part.mesh);
  auto compound = std::make_unique<btCompoundShape>();
  for (const auto& piece : part.convex_pieces) {
    auto hull = std::make_unique<btConvexHullShape>();
    for (const Eigen::Vector3f& v : piece) hull->addPoint(to_bt(Eigen::Vector3d(v.cast<double>() - com)), false);
    hull->recalcLocalAabb();
    hull->optimizeConvexHull();
    hull->setMargin(static_cast<btScalar>(0.2 / kUnitMm));  // 0.2 mm
    btTransform id;
    id.setIdentity();
    compound->addChildShape(id, hull.get());
    w.shapes.push_back(std::move(hull));
  }
  btCollisionShape* shape = compound.get();
  w.shapes.push_back(std::move(compound));
  const double volume_mm3 = std::max(std::abs(signed_volume(part.mesh)), 1.0);
  const double mass_kg = volume_mm3 * 1e-3 * c.density_g_cm3 * 1e-3;

  // Drop positions: a grid of cells of the part's diameter over the central part of the floor,
  // layer above layer, so a heap forms (full); or a few separated cells over the whole floor
  // (low). Random orientation and jitter per part.
  std::mt19937_64 rng(c.seed * 0x9E3779B97F4A7C15ull + 0x9113);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double d = std::max(part.diameter_mm, 5.0);
  const double margin = 0.5 * d + 2.0;
  const double spread = full ? 0.6 : 1.0;  // share of the floor the drop grid covers
  const double Ls = spread * L, Ws = spread * W;
  const int nx = std::max(1, static_cast<int>((Ls - 2 * margin) / d) + 1);
  const int ny = std::max(1, static_cast<int>((Ws - 2 * margin) / d) + 1);
  std::vector<std::pair<int, int>> cells;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) cells.emplace_back(ix, iy);
  std::vector<btRigidBody*> parts;
  for (int k = 0; k < count; ++k) {
    const int layer = k / static_cast<int>(cells.size());
    size_t cell_index = static_cast<size_t>(k) % cells.size();
    if (!full) {  // low bin: spread the few parts over the cells
      cell_index = static_cast<size_t>(std::floor((k + 0.5) * static_cast<double>(cells.size()) / count)) % cells.size();
    }
    const auto [ix, iy] = cells[cell_index];
    const double x = nx == 1 ? 0.0 : -Ls / 2 + margin + ix * (Ls - 2 * margin) / (nx - 1);
    const double y = ny == 1 ? 0.0 : -Ws / 2 + margin + iy * (Ws - 2 * margin) / (ny - 1);
    const double jitter = 0.15 * d;
    Pose pose = Pose::Identity();
    pose.linear() = random_rotation(rng).toRotationMatrix();
    pose.translation() = Eigen::Vector3d(x + jitter * (2 * unit(rng) - 1), y + jitter * (2 * unit(rng) - 1),
                                         (full ? 0.6 * d : 0.55 * d) + layer * 1.05 * d + 2.0);
    btRigidBody* body = w.add(shape, mass_kg, to_bt(pose), c);
    body->setCcdMotionThreshold(static_cast<btScalar>(0.5 / kUnitMm));
    body->setCcdSweptSphereRadius(static_cast<btScalar>(0.5 / kUnitMm));
    body->setDamping(static_cast<btScalar>(0.05), static_cast<btScalar>(0.2));
    // Bullet puts a body to sleep after 2 s below 3 mm/s and 0.3 rad/s: that ends the contact
    // jitter of lying cylinders; a sleeping body is at rest (it wakes when something hits it).
    body->setSleepingThresholds(static_cast<btScalar>(3.0 / kUnitMm), static_cast<btScalar>(0.3));
    parts.push_back(body);
  }

  PileResult result;
  result.dropped = count;
  const auto steps_hold = static_cast<int>(std::ceil(c.rest_hold_s / c.time_step_s));
  const auto max_steps = static_cast<int>(std::ceil(c.max_time_s / c.time_step_s));
  // At rest: over the last rest_hold_s no part moved more than rest_motion_mm or turned more
  // than rest_turn_deg. (Velocities are a poor test: stacked hulls jitter at a few mm/s in Bullet
  // with sub-0.1 mm amplitude.) After 60 % of the time limit the parts are damped strongly so a
  // pile that still creeps comes to rest where it is.
  std::vector<btTransform> snapshot;
  for (const btRigidBody* b : parts) snapshot.push_back(b->getWorldTransform());
  bool damped = false;
  int step = 0;
  for (; step < max_steps; ++step) {
    if (!damped && step > static_cast<int>(0.6 * max_steps)) {
      for (btRigidBody* b : parts) b->setDamping(static_cast<btScalar>(0.9), static_cast<btScalar>(0.9));
      damped = true;
    }
    w.world.stepSimulation(static_cast<btScalar>(c.time_step_s), 0);
    if ((step + 1) % steps_hold != 0) continue;
    double moved = 0.0, turned = 0.0, worst = 0.0;
    for (size_t i = 0; i < parts.size(); ++i) {
      const btTransform& now = parts[i]->getWorldTransform();
      const double m = static_cast<double>((now.getOrigin() - snapshot[i].getOrigin()).length()) * kUnitMm;
      // Angle of the relative rotation by atan2 (Bullet's angleShortestPath takes acos of a value
      // that rounding can push above 1, giving NaN for a body that did not move).
      const btQuaternion q = snapshot[i].getRotation().inverse() * now.getRotation();
      const double vec = std::sqrt(static_cast<double>(q.x() * q.x() + q.y() * q.y() + q.z() * q.z()));
      const double a = 2.0 * std::atan2(vec, std::abs(static_cast<double>(q.w())));
      moved = std::max(moved, m);
      turned = std::max(turned, a);
      // The part furthest from passing the test (relative to its thresholds).
      const double badness = std::max(m / c.rest_motion_mm, a / (c.rest_turn_deg * std::numbers::pi / 180.0));
      if (badness > worst) worst = badness, result.slowest_part = static_cast<int>(i);
      snapshot[i] = now;
    }
    result.last_motion_mm = moved;
    result.last_turn_deg = turned * 180.0 / std::numbers::pi;
    if (moved < c.rest_motion_mm && turned < c.rest_turn_deg * std::numbers::pi / 180.0 &&
        (step + 1) * c.time_step_s > 0.5) {
      result.at_rest = true;
      break;
    }
  }
  result.simulated_s = (step + 1) * c.time_step_s;
  if (!result.at_rest)
    spdlog::warn("pile of {} x {} not at rest after {:.1f} s simulated", count, part.name, c.max_time_s);

  Pose com_offset = Pose::Identity();
  com_offset.translation() = -com;
  for (const btRigidBody* b : parts) {
    const Pose T_world_object = from_bt(b->getWorldTransform()) * com_offset;
    const Eigen::Vector3d p = T_world_object * com;
    const bool inside = std::abs(p.x()) < L / 2 && std::abs(p.y()) < W / 2 && p.z() > -1.0;
    if (!inside) {
      spdlog::info("a {} came to rest outside the bin and is left out", part.name);
      continue;
    }
    result.objects.push_back({part_index, T_world_object});
  }
  return result;
}

}  // namespace binfuse::sim
