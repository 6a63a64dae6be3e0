#include "sim/cloth.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

namespace graspflow::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kGravity = 9.81;

double node_spacing(const TowelSpec& t) { return std::max(t.width_m, t.length_m) / (t.resolution - 1); }

cv::Vec2d corner_uv(const TowelSpec& t, int k) {
  switch (((k % 4) + 4) % 4) {
    case 0: return {0, 0};
    case 1: return {t.width_m, 0};
    case 2: return {t.width_m, t.length_m};
    default: return {0, t.length_m};
  }
}

btVector3 bt(const cv::Vec3d& v) { return {btScalar(v[0]), btScalar(v[1]), btScalar(v[2])}; }
}  // namespace

const char* to_string(Pattern p) {
  switch (p) {
    case Pattern::Plain: return "plain";
    case Pattern::Stripes: return "stripes";
    case Pattern::Checks: return "checks";
  }
  return "?";
}

bool parse_pattern(const std::string& text, Pattern& out) {
  for (Pattern p : {Pattern::Plain, Pattern::Stripes, Pattern::Checks})
    if (text == to_string(p)) return out = p, true;
  return false;
}

const char* to_string(GripKind g) {
  switch (g) {
    case GripKind::Point: return "point";
    case GripKind::Corner: return "corner";
    case GripKind::TwoCorners: return "two_corners";
  }
  return "?";
}

bool parse_grip(const std::string& text, GripKind& out) {
  for (GripKind g : {GripKind::Point, GripKind::Corner, GripKind::TwoCorners})
    if (text == to_string(g)) return out = g, true;
  return false;
}

std::vector<int> held_corners(const GripSpec& grip) {
  switch (grip.kind) {
    case GripKind::Point: return {};
    case GripKind::Corner: return {grip.corner % 4};
    case GripKind::TwoCorners: return {grip.corner % 4, (grip.corner + 1) % 4};
  }
  return {};
}

// Bullet's objects, in the order they must be made (and the reverse of the order they go).
struct ClothSim::World {
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  btSoftBody* cloth = nullptr;
  int nx = 0, ny = 0;
  std::vector<cv::Vec2d> uv;
  std::vector<int> held;
  std::vector<cv::Vec3d> held_offset;  // from the grip, before any turn
  double thickness = 0;
  uint64_t self_contacts = 0;

  // Self-collision: nodes that are far apart on the cloth (more than two cells) but nearer than
  // `thickness` in space are pushed apart along the line between them, the held ones not at
  // all. A spatial hash of cells `thickness` wide finds the pairs in linear time.
  void keep_thickness() {
    if (thickness <= 0) return;
    btSoftBody::tNodeArray& nodes = cloth->m_nodes;
    const int count = nodes.size();
    const double cell = thickness;
    std::unordered_map<uint64_t, std::vector<int>> grid;
    grid.reserve(static_cast<size_t>(count));
    const auto key = [&](long x, long y, long z) {
      return (static_cast<uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<uint64_t>(y & 0x1FFFFF) << 21) |
             static_cast<uint64_t>(z & 0x1FFFFF);
    };
    std::vector<std::array<long, 3>> at(static_cast<size_t>(count));
    for (int i = 0; i < count; ++i) {
      const btVector3& x = nodes[i].m_x;
      at[i] = {std::lround(std::floor(x.x() / cell)), std::lround(std::floor(x.y() / cell)),
               std::lround(std::floor(x.z() / cell))};
      grid[key(at[i][0], at[i][1], at[i][2])].push_back(i);
    }
    for (int i = 0; i < count; ++i)
      for (long dx = -1; dx <= 1; ++dx)
        for (long dy = -1; dy <= 1; ++dy)
          for (long dz = -1; dz <= 1; ++dz) {
            const auto found = grid.find(key(at[i][0] + dx, at[i][1] + dy, at[i][2] + dz));
            if (found == grid.end()) continue;
            for (int j : found->second) {
              if (j <= i) continue;
              if (std::abs(i % nx - j % nx) <= 2 && std::abs(i / nx - j / nx) <= 2) continue;
              btSoftBody::Node& a = nodes[i];
              btSoftBody::Node& b = nodes[j];
              const btVector3 d = b.m_x - a.m_x;
              const double dist = d.length();
              if (dist >= thickness || dist < 1e-9) continue;
              const double wa = a.m_im, wb = b.m_im;
              if (wa + wb == 0) continue;
              const btVector3 push = d * btScalar((thickness - dist) / dist / (wa + wb));
              a.m_x -= push * btScalar(wa);
              b.m_x += push * btScalar(wb);
              // An inelastic contact: the speed at which the two close on each other goes.
              // The positions' push adds none (Bullet's next step moves each node on from where
              // it is now by its velocity), so a resting contact does not tremble.
              const btVector3 normal = d / btScalar(dist);
              const double closing = (b.m_v - a.m_v).dot(normal);
              if (closing < 0) {
                const btVector3 impulse = normal * btScalar(closing / (wa + wb));
                a.m_v += impulse * btScalar(wa);
                b.m_v -= impulse * btScalar(wb);
              }
              ++self_contacts;
            }
          }
  }

  // The towel's cloth, flat, its towel coordinates (0,0), (width,0), (0,length) and
  // (width,length) at c00, c10, c01 and c11; nothing held yet.
  void make(const TowelSpec& towel, const cv::Vec3d& c00, const cv::Vec3d& c10, const cv::Vec3d& c01,
            const cv::Vec3d& c11, double air_damping) {
    const double spacing = node_spacing(towel);
    nx = std::max(2, static_cast<int>(std::lround(towel.width_m / spacing)) + 1);
    ny = std::max(2, static_cast<int>(std::lround(towel.length_m / spacing)) + 1);
    btSoftBodyWorldInfo& info = world.getWorldInfo();
    info.m_gravity = btVector3(0, btScalar(kGravity), 0);  // y points down
    info.air_density = 1.2f;
    info.m_sparsesdf.Initialize();
    world.setGravity(info.m_gravity);
    cloth = btSoftBodyHelpers::CreatePatch(info, bt(c00), bt(c10), bt(c01), bt(c11), nx, ny, 0, true);
    cloth->getCollisionShape()->setMargin(btScalar(spacing * 0.25));
    cloth->m_materials[0]->m_kLST = btScalar(towel.stretch);
    if (towel.hem > 0) {
      // The hems: links along each side between nodes 2, 3 and 4 apart, of their own material,
      // so that a side bends over no fewer than four cells.
      btSoftBody::Material* hem = cloth->appendMaterial();
      hem->m_kLST = btScalar(towel.hem);
      for (const GridSide& side : grid_sides(nx, ny))
        for (int k = 0; k < side.count; ++k)
          for (int apart = 2; apart <= 4 && k + apart < side.count; ++apart)
            cloth->appendLink(side.first + k * side.step, side.first + (k + apart) * side.step, hem);
    }
    cloth->m_cfg.kDP = btScalar(air_damping);
    cloth->m_cfg.piterations = 8;
    cloth->setTotalMass(btScalar(towel.mass_kg));
    // CreatePatch numbers its nodes row by row from corner 0, u along the rows.
    uv.resize(static_cast<size_t>(nx * ny));
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix)
        uv[static_cast<size_t>(iy * nx + ix)] =
            cv::Vec2d(ix * towel.width_m / (nx - 1), iy * towel.length_m / (ny - 1));
  }

  // Node i is held from now on, at its offset from `grip`.
  void hold(int i, const cv::Vec3d& grip) {
    cloth->setMass(i, 0);
    held.push_back(i);
    const btVector3& x = cloth->m_nodes[i].m_x;
    held_offset.emplace_back(x.x() - grip[0], x.y() - grip[1], x.z() - grip[2]);
  }

  // Puts the cloth in the world, bent as a plate from each step on; ClothSim::step keeps its
  // thickness.
  void start(const TowelSpec& towel, double thickness_m, double time_step_s) {
    // Bending rigidity per unit width, B = w c^3 (Peirce's bending length c, weight w per area).
    const double weight = towel.mass_kg * kGravity / (towel.width_m * towel.length_m);
    const double rigidity = weight * std::pow(towel.bending_length_m, 3);
    build_bending(rigidity, time_step_s, towel.width_m / (nx - 1), towel.length_m / (ny - 1));
    world.addSoftBody(cloth);
    thickness = thickness_m;
    // btSoftRigidDynamicsWorld calls its "pre-tick" callback before the nodes' predicted motion:
    // the bending changes the velocities the motion is predicted from.
    world.setInternalTickCallback(
        [](btDynamicsWorld* dw, btScalar) { static_cast<World*>(dw->getWorldUserInfo())->bend(); }, this, true);
  }

  // Bending (Bergou et al., "A quadratic bending model for inextensible surfaces", 2006, on
  // the grid's rows and columns): E = 1/2 sum k |x_a - 2 x_b + x_c|^2 over every three nodes in
  // a row or column. The force -K x is linear with a constant K, so it is integrated implicitly
  // (backward Euler, the held nodes fixed) with one factorisation for the whole run: explicit
  // forces this stiff would need a step several times shorter than the simulation's at the
  // finest node spacing. Bullet's own bending links (generateBendingConstraints) are position
  // constraints whose stiffness is set by the node spacing far more than by their kLST, which
  // made a small towel limper than a large one of the same cloth.
  Eigen::SparseMatrix<double> bending;                          // K, n x n (the same for x, y and z)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> implicit;  // M_FF + h^2 K_FF
  std::vector<int> free_index;                                  // node -> row of the free block, -1 held
  double step_s = 0;

  void build_bending(double rigidity, double h, double su, double sv) {
    const int n = cloth->m_nodes.size();
    std::vector<Eigen::Triplet<double>> terms;
    // A row's three nodes stand for a strip sv wide and su long per node: with the curvature
    // |d| / su^2, E = 1/2 B |d|^2 sv / su^3; a column's the same with su and sv swapped.
    const double k_row = rigidity * sv / (su * su * su), k_column = rigidity * su / (sv * sv * sv);
    const auto add_triple = [&](double k, int a, int b, int c) {
      const int id[3] = {a, b, c};
      const double d[3] = {1, -2, 1};
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) terms.emplace_back(id[i], id[j], k * d[i] * d[j]);
    };
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 1; ix + 1 < nx; ++ix) add_triple(k_row, iy * nx + ix - 1, iy * nx + ix, iy * nx + ix + 1);
    for (int ix = 0; ix < nx; ++ix)
      for (int iy = 1; iy + 1 < ny; ++iy) add_triple(k_column, (iy - 1) * nx + ix, iy * nx + ix, (iy + 1) * nx + ix);
    bending.resize(n, n);
    bending.setFromTriplets(terms.begin(), terms.end());
    free_index.assign(static_cast<size_t>(n), -1);
    int free_count = 0;
    for (int i = 0; i < n; ++i)
      if (cloth->m_nodes[i].m_im > 0) free_index[static_cast<size_t>(i)] = free_count++;
    std::vector<Eigen::Triplet<double>> a;
    for (int col = 0; col < n; ++col)
      for (Eigen::SparseMatrix<double>::InnerIterator it(bending, col); it; ++it) {
        const int fi = free_index[static_cast<size_t>(it.row())], fj = free_index[static_cast<size_t>(col)];
        if (fi >= 0 && fj >= 0) a.emplace_back(fi, fj, h * h * it.value());
      }
    for (int i = 0; i < n; ++i)
      if (const int f = free_index[static_cast<size_t>(i)]; f >= 0) a.emplace_back(f, f, 1.0 / cloth->m_nodes[i].m_im);
    Eigen::SparseMatrix<double> system(free_count, free_count);
    system.setFromTriplets(a.begin(), a.end());
    implicit.compute(system);
    step_s = h;
  }

  // One backward-Euler step of the bending force alone, as a change of the free nodes'
  // velocities before Bullet moves them: (M + h^2 K) dv = -h K (x + h v). Runs every step, so
  // its matrices are kept between steps rather than allocated anew.
  Eigen::MatrixXd bend_x, bend_v, bend_force, bend_rhs, bend_dv;
  void bend() {
    if (step_s <= 0) return;
    btSoftBody::tNodeArray& nodes = cloth->m_nodes;
    const int n = nodes.size();
    const double h = step_s;
    bend_x.resize(n, 3);
    bend_v.resize(n, 3);
    for (int i = 0; i < n; ++i)
      for (int c = 0; c < 3; ++c) bend_x(i, c) = nodes[i].m_x[c], bend_v(i, c) = nodes[i].m_v[c];
    bend_x += h * bend_v;
    bend_force.noalias() = -(bending * bend_x);
    bend_rhs.resize(implicit.rows(), 3);
    for (int i = 0; i < n; ++i)
      if (const int f = free_index[static_cast<size_t>(i)]; f >= 0) bend_rhs.row(f) = h * bend_force.row(i);
    bend_dv = implicit.solve(bend_rhs);
    for (int i = 0; i < n; ++i)
      if (const int f = free_index[static_cast<size_t>(i)]; f >= 0)
        nodes[i].m_v += btVector3(btScalar(bend_dv(f, 0)), btScalar(bend_dv(f, 1)), btScalar(bend_dv(f, 2)));
  }

  ~World() {
    if (cloth) {
      world.removeSoftBody(cloth);
      delete cloth;
    }
  }
};

ClothSim::ClothSim(const TowelSpec& towel, const GripSpec& grip, const SimSettings& settings, uint64_t seed)
    : world_(std::make_unique<World>()), towel_(towel), grip_(grip), settings_(settings), seed_(seed) {}

ClothSim::~ClothSim() = default;

void ClothSim::drop() {
  World& w = *world_;
  std::mt19937_64 rng(seed_);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double spacing = node_spacing(towel_);

  // Where the flat towel starts: an affine map from towel coordinates to the camera frame that
  // puts the grip's point of the cloth at the grip. Held by a point or one corner, the towel
  // starts nearly horizontal at a random heading and falls; by two corners, it starts hanging
  // nearly flat below the edge between them.
  cv::Vec2d grip_uv;
  cv::Vec3d du, dv;  // camera-frame displacement per metre of u and of v
  const cv::Vec3d& g = grip_.position;
  if (grip_.kind == GripKind::TwoCorners) {
    const cv::Vec2d a = corner_uv(towel_, grip_.corner), b = corner_uv(towel_, grip_.corner + 1);
    grip_uv = (a + b) * 0.5;
    const cv::Vec2d along = (b - a) / cv::norm(b - a);
    const cv::Vec2d across(-along[1], along[0]);  // the other towel axis
    const double tilt = (unit(rng) - 0.5) * 0.6;   // out of the vertical plane, rad
    const cv::Vec3d x(1, 0, 0), down(0, std::cos(tilt), std::sin(tilt));
    // The towel point grip_uv + s * along + t * across goes to g + s * x + |t| * down; across
    // points into the towel from the held edge for corner pairs 0-1 and 1-2 and out of it for
    // 2-3 and 3-0, hence the sign.
    const cv::Vec2d centre(towel_.width_m / 2, towel_.length_m / 2);
    const double sign = (centre - grip_uv).dot(across) >= 0 ? 1.0 : -1.0;
    du = x * along[0] + down * (sign * across[0]);
    dv = x * along[1] + down * (sign * across[1]);
  } else {
    grip_uv = grip_.kind == GripKind::Corner ? corner_uv(towel_, grip_.corner) : cv::Vec2d(grip_.point_uv);
    const double heading = unit(rng) * 2 * kPi;
    const double tilt_a = (unit(rng) - 0.5) * 0.5, tilt_b = (unit(rng) - 0.5) * 0.5;
    const cv::Vec3d ex(std::cos(heading), std::tan(tilt_a), std::sin(heading));
    const cv::Vec3d ez(-std::sin(heading), std::tan(tilt_b), std::cos(heading));
    du = ex;
    dv = ez;
  }
  const auto place = [&](cv::Vec2d uv) { return g + du * (uv[0] - grip_uv[0]) + dv * (uv[1] - grip_uv[1]); };

  w.make(towel_, place({0, 0}), place({towel_.width_m, 0}), place({0, towel_.length_m}),
         place({towel_.width_m, towel_.length_m}), settings_.air_damping);
  btSoftBody& cloth = *w.cloth;

  // The fingers hold the cloth within their radius, at least the nearest few nodes.
  const double radius = std::max(grip_.radius_m, spacing * 1.5);
  std::vector<cv::Vec2d> held_uv{grip_uv};
  if (grip_.kind == GripKind::TwoCorners)
    held_uv = {corner_uv(towel_, grip_.corner), corner_uv(towel_, grip_.corner + 1)};
  for (int i = 0; i < cloth.m_nodes.size(); ++i)
    for (const cv::Vec2d& h : held_uv)
      if (cv::norm(w.uv[static_cast<size_t>(i)] - h) <= radius) {
        w.hold(i, g);
        break;
      }
  // A random push, as the shake before each attempt in source 000 gives.
  std::normal_distribution<double> push(0.0, 0.3);
  for (int i = 0; i < cloth.m_nodes.size(); ++i)
    if (cloth.m_nodes[i].m_im > 0) cloth.m_nodes[i].m_v = btVector3(btScalar(push(rng)), 0, btScalar(push(rng)));
  w.start(towel_, settings_.thickness * spacing, settings_.time_step_s);
  step(static_cast<int>(std::lround(settings_.drop_s / settings_.time_step_s)), 0);
}

void ClothSim::turn(double degrees) {
  const int turning = std::max(1, static_cast<int>(std::lround(settings_.turn_s / settings_.time_step_s)));
  step(turning, degrees / (turning * settings_.time_step_s));
  step(static_cast<int>(std::lround(settings_.settle_s / settings_.time_step_s)), 0);
}

void ClothSim::step(int steps, double turn_rate_deg_per_s) {
  World& w = *world_;
  const double dt = settings_.time_step_s;
  for (int s = 0; s < steps; ++s) {
    // Bullet moves every node by its velocity, held ones too (they only ignore forces), so the
    // fingers are moved by giving the held nodes the velocity that takes them to where the
    // grip's rotation puts them at the end of this step, and none when it does not turn.
    rotation_deg_ += turn_rate_deg_per_s * dt;
    const double r = rotation_deg_ * kPi / 180, c = std::cos(r), sn = std::sin(r);
    for (size_t k = 0; k < w.held.size(); ++k) {
      // About the vertical (y) axis through the grip; the same sense as capture.flat_towel.
      const cv::Vec3d& o = w.held_offset[k];
      const cv::Vec3d target = grip_.position + cv::Vec3d(o[0] * c - o[2] * sn, o[1], o[0] * sn + o[2] * c);
      btSoftBody::Node& n = w.cloth->m_nodes[w.held[k]];
      n.m_v = (bt(target) - n.m_x) / btScalar(dt);
    }
    w.world.stepSimulation(btScalar(dt), 1, btScalar(dt));
    // Bullet's soft bodies collide with other bodies but not with themselves (its cluster
    // self-collision, CL_SELF, found no contact in these scenes), so the cloth keeps its
    // thickness here, on the positions the step leaves after its links are solved. Kept before
    // them (in the world's post-tick callback) the links pulled the layers back together each
    // step and the cloth trembled by 3 to 4 mm a view.
    w.keep_thickness();
    simulated_s_ += dt;
  }
}

double ClothSim::cantilever_bending_length(const TowelSpec& towel, double overhang_m, const SimSettings& settings,
                                           double settle_s) {
  // The strip: the towel's cloth at its node spacing and weight per area, lying along +z (y
  // down), its first two rows of nodes held: the clamp, its edge at z = 0.
  const double spacing = node_spacing(towel);
  TowelSpec strip = towel;
  strip.hem = 0;
  const int cells = std::max(2, static_cast<int>(std::lround(overhang_m / spacing))) + 1;
  strip.width_m = 2 * spacing;
  strip.length_m = cells * spacing;
  strip.resolution = cells + 1;
  strip.mass_kg = towel.mass_kg / (towel.width_m * towel.length_m) * strip.width_m * strip.length_m;
  World w;
  w.make(strip, {0, 0, -spacing}, {strip.width_m, 0, -spacing}, {0, 0, strip.length_m - spacing},
         {strip.width_m, 0, strip.length_m - spacing}, settings.air_damping);
  for (int i = 0; i < 2 * w.nx; ++i) w.hold(i, {0, 0, 0});
  w.start(strip, 0, settings.time_step_s);
  const int steps = static_cast<int>(std::lround(settle_s / settings.time_step_s));
  for (int s = 0; s < steps; ++s)
    w.world.stepSimulation(btScalar(settings.time_step_s), 1, btScalar(settings.time_step_s));
  double y = 0, z = 0;  // the free end, summed over its nodes (the angle needs no mean)
  for (int i = (w.ny - 1) * w.nx; i < w.ny * w.nx; ++i) {
    y += w.cloth->m_nodes[i].m_x.y();
    z += w.cloth->m_nodes[i].m_x.z();
  }
  const double theta = std::atan2(y, z), overhang = strip.length_m - spacing;
  return overhang * std::cbrt(std::cos(theta / 2) / (8 * std::tan(theta)));
}

uint64_t ClothSim::self_contacts() const { return world_->self_contacts; }

double ClothSim::max_speed() const {
  double fastest = 0;
  for (int i = 0; i < world_->cloth->m_nodes.size(); ++i)
    if (world_->cloth->m_nodes[i].m_im > 0)
      fastest = std::max(fastest, static_cast<double>(world_->cloth->m_nodes[i].m_v.length()));
  return fastest;
}

double ClothSim::mean_speed() const {
  double sum = 0;
  for (int i = 0; i < world_->cloth->m_nodes.size(); ++i) sum += world_->cloth->m_nodes[i].m_v.length();
  return sum / world_->cloth->m_nodes.size();
}

ClothMesh ClothSim::mesh() const {
  const World& w = *world_;
  const btSoftBody& cloth = *w.cloth;
  ClothMesh m;
  m.positions.reserve(static_cast<size_t>(cloth.m_nodes.size()));
  for (int i = 0; i < cloth.m_nodes.size(); ++i) {
    const btVector3& x = cloth.m_nodes[i].m_x;
    m.positions.emplace_back(x.x(), x.y(), x.z());
  }
  m.uv = w.uv;
  const btSoftBody::Node* first = &cloth.m_nodes[0];
  for (int f = 0; f < cloth.m_faces.size(); ++f) {
    const btSoftBody::Face& face = cloth.m_faces[f];
    m.triangles.emplace_back(static_cast<int>(face.m_n[0] - first), static_cast<int>(face.m_n[1] - first),
                             static_cast<int>(face.m_n[2] - first));
  }
  m.corner_nodes = {0, w.nx - 1, w.nx * w.ny - 1, (w.ny - 1) * w.nx};
  m.held_nodes = w.held;
  return m;
}

}  // namespace graspflow::sim
