#include "sim/cloth_world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include <BulletSoftBody/btSoftBodyHelpers.h>
#include <BulletSoftBody/btSoftBodyRigidBodyCollisionConfiguration.h>
#include <BulletSoftBody/btSoftRigidDynamicsWorld.h>
#include <btBulletDynamicsCommon.h>

namespace graspflow::sim {

namespace {
btVector3 bt(const cv::Vec3d& v) { return {btScalar(v[0]), btScalar(v[1]), btScalar(v[2])}; }
cv::Vec3d cv3(const btVector3& v) { return {v.x(), v.y(), v.z()}; }
}  // namespace

double node_spacing(const TowelSpec& t) { return std::max(t.width_m, t.length_m) / (t.resolution - 1); }

cv::Vec2d corner_uv(const TowelSpec& t, int k) {
  switch (((k % 4) + 4) % 4) {
    case 0: return {0, 0};
    case 1: return {t.width_m, 0};
    case 2: return {t.width_m, t.length_m};
    default: return {0, t.length_m};
  }
}

// Bullet's objects, in the order they must be made (and the reverse of the order they go).
struct ClothWorld::Bullet {
  btSoftBodyRigidBodyCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btSoftRigidDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
};

// One towel's cloth and its bending.
//
// Bending (Bergou et al., "A quadratic bending model for inextensible surfaces", 2006, on the
// grid's rows and columns): E = 1/2 sum k |x_a - 2 x_b + x_c|^2 over every three nodes in a row
// or column. The force -K x is linear with a constant K, so it is integrated implicitly
// (backward Euler, the held nodes fixed) with one factorisation while the held nodes stay the
// same: explicit forces this stiff would need a step several times shorter than the
// simulation's at the finest node spacing. Bullet's own bending links
// (generateBendingConstraints) are position constraints whose stiffness is set by the node
// spacing far more than by their kLST, which made a small towel limper than a large one of the
// same cloth.
struct ClothWorld::Cloth {
  btSoftBody* body = nullptr;
  btSoftRigidDynamicsWorld* world = nullptr;
  TowelSpec towel;
  int nx = 0, ny = 0;
  std::vector<cv::Vec2d> uv;
  std::vector<double> inverse_mass;        // each node's while free
  std::vector<char> is_held;
  std::vector<char> steered;
  std::vector<cv::Vec3d> target;
  bool factorised = false;                 // the implicit system matches the held nodes
  Eigen::SparseMatrix<double> bending;     // K, n x n (the same for x, y and z)
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> implicit;  // M_FF + h^2 K_FF
  std::vector<int> free_index;             // node -> row of the free block, -1 held
  double step_s = 0;
  Eigen::MatrixXd bend_x, bend_v, bend_force, bend_rhs, bend_dv;

  ~Cloth() {
    if (body) {
      world->removeSoftBody(body);
      delete body;
    }
  }

  void build_stiffness(double gravity) {
    // Bending rigidity per unit width, B = w c^3 (Peirce's bending length c, weight w per area).
    const double weight = towel.mass_kg * gravity / (towel.width_m * towel.length_m);
    const double rigidity = weight * std::pow(towel.bending_length_m, 3);
    const double su = towel.width_m / (nx - 1), sv = towel.length_m / (ny - 1);
    const int n = body->m_nodes.size();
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
  }

  // The implicit system for the free nodes as they are now.
  void factorise(double h) {
    const int n = body->m_nodes.size();
    free_index.assign(static_cast<size_t>(n), -1);
    int free_count = 0;
    for (int i = 0; i < n; ++i)
      if (body->m_nodes[i].m_im > 0) free_index[static_cast<size_t>(i)] = free_count++;
    std::vector<Eigen::Triplet<double>> a;
    for (int col = 0; col < n; ++col)
      for (Eigen::SparseMatrix<double>::InnerIterator it(bending, col); it; ++it) {
        const int fi = free_index[static_cast<size_t>(it.row())], fj = free_index[static_cast<size_t>(col)];
        if (fi >= 0 && fj >= 0) a.emplace_back(fi, fj, h * h * it.value());
      }
    for (int i = 0; i < n; ++i)
      if (const int f = free_index[static_cast<size_t>(i)]; f >= 0) a.emplace_back(f, f, 1.0 / body->m_nodes[i].m_im);
    Eigen::SparseMatrix<double> system(free_count, free_count);
    system.setFromTriplets(a.begin(), a.end());
    if (free_count > 0) implicit.compute(system);
    step_s = free_count > 0 ? h : 0;
    factorised = true;
  }

  // One backward-Euler step of the bending force alone, as a change of the free nodes'
  // velocities before Bullet moves them: (M + h^2 K) dv = -h K (x + h v). Runs every step, so
  // its matrices are kept between steps rather than allocated anew.
  void bend() {
    if (step_s <= 0) return;
    btSoftBody::tNodeArray& nodes = body->m_nodes;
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
};

ClothWorld::ClothWorld(const ClothWorldSettings& settings) : bullet_(std::make_unique<Bullet>()), settings_(settings) {
  btSoftBodyWorldInfo& info = bullet_->world.getWorldInfo();
  info.m_gravity = bt(settings.gravity);
  info.air_density = 1.2f;
  info.m_sparsesdf.Initialize();
  bullet_->world.setGravity(info.m_gravity);
  // btSoftRigidDynamicsWorld calls its "pre-tick" callback before the nodes' predicted motion:
  // the bending changes the velocities the motion is predicted from.
  bullet_->world.setInternalTickCallback(
      [](btDynamicsWorld* dw, btScalar) {
        for (auto& c : static_cast<ClothWorld*>(dw->getWorldUserInfo())->cloths_) c->bend();
      },
      this, true);
}

ClothWorld::~ClothWorld() {
  cloths_.clear();  // before the Bullet world they are in
}

int ClothWorld::add_cloth(const TowelSpec& towel, const cv::Vec3d& c00, const cv::Vec3d& c10, const cv::Vec3d& c01,
                          const cv::Vec3d& c11) {
  auto c = std::make_unique<Cloth>();
  c->towel = towel;
  c->world = &bullet_->world;
  const double spacing = node_spacing(towel);
  c->nx = std::max(2, static_cast<int>(std::lround(towel.width_m / spacing)) + 1);
  c->ny = std::max(2, static_cast<int>(std::lround(towel.length_m / spacing)) + 1);
  btSoftBodyWorldInfo& info = bullet_->world.getWorldInfo();
  c->body = btSoftBodyHelpers::CreatePatch(info, bt(c00), bt(c10), bt(c01), bt(c11), c->nx, c->ny, 0, true);
  btSoftBody& body = *c->body;
  body.getCollisionShape()->setMargin(btScalar(spacing * 0.25));
  body.m_materials[0]->m_kLST = btScalar(towel.stretch);
  if (towel.hem > 0) {
    // The hems: links along each side between nodes 2, 3 and 4 apart, of their own material,
    // so that a side bends over no fewer than four cells.
    btSoftBody::Material* hem = body.appendMaterial();
    hem->m_kLST = btScalar(towel.hem);
    for (const GridSide& side : grid_sides(c->nx, c->ny))
      for (int k = 0; k < side.count; ++k)
        for (int apart = 2; apart <= 4 && k + apart < side.count; ++apart)
          body.appendLink(side.first + k * side.step, side.first + (k + apart) * side.step, hem);
  }
  body.m_cfg.kDP = btScalar(settings_.air_damping);
  body.m_cfg.piterations = 8;
  body.setTotalMass(btScalar(towel.mass_kg));
  // CreatePatch numbers its nodes row by row from corner 0, u along the rows.
  const int n = body.m_nodes.size();
  c->uv.resize(static_cast<size_t>(n));
  for (int iy = 0; iy < c->ny; ++iy)
    for (int ix = 0; ix < c->nx; ++ix)
      c->uv[static_cast<size_t>(iy * c->nx + ix)] =
          cv::Vec2d(ix * towel.width_m / (c->nx - 1), iy * towel.length_m / (c->ny - 1));
  c->inverse_mass.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) c->inverse_mass[static_cast<size_t>(i)] = body.m_nodes[i].m_im;
  c->is_held.assign(static_cast<size_t>(n), 0);
  c->steered.assign(static_cast<size_t>(n), 0);
  c->target.assign(static_cast<size_t>(n), cv::Vec3d());
  c->build_stiffness(cv::norm(settings_.gravity));
  bullet_->world.addSoftBody(c->body);
  cloths_.push_back(std::move(c));
  return static_cast<int>(cloths_.size()) - 1;
}

void ClothWorld::add_box(const cv::Vec3d& centre, const cv::Vec3d& half_size, const cv::Matx33d& rotation) {
  solids_.push_back({false, centre, half_size, rotation});
}

void ClothWorld::add_cylinder(const cv::Vec3d& centre, double radius, double half_height, const cv::Matx33d& rotation) {
  solids_.push_back({true, centre, {radius, radius, half_height}, rotation});
}

int ClothWorld::cloths() const { return static_cast<int>(cloths_.size()); }
int ClothWorld::nodes(int cloth) const { return cloths_.at(static_cast<size_t>(cloth))->body->m_nodes.size(); }
int ClothWorld::grid_nx(int cloth) const { return cloths_.at(static_cast<size_t>(cloth))->nx; }
int ClothWorld::grid_ny(int cloth) const { return cloths_.at(static_cast<size_t>(cloth))->ny; }
const TowelSpec& ClothWorld::towel(int cloth) const { return cloths_.at(static_cast<size_t>(cloth))->towel; }

cv::Vec3d ClothWorld::position(int cloth, int node) const {
  return cv3(cloths_.at(static_cast<size_t>(cloth))->body->m_nodes[node].m_x);
}
cv::Vec3d ClothWorld::velocity(int cloth, int node) const {
  return cv3(cloths_.at(static_cast<size_t>(cloth))->body->m_nodes[node].m_v);
}
void ClothWorld::set_velocity(int cloth, int node, const cv::Vec3d& v) {
  cloths_.at(static_cast<size_t>(cloth))->body->m_nodes[node].m_v = bt(v);
}
cv::Vec2d ClothWorld::uv(int cloth, int node) const {
  return cloths_.at(static_cast<size_t>(cloth))->uv.at(static_cast<size_t>(node));
}

void ClothWorld::hold(int cloth, int node) {
  Cloth& c = *cloths_.at(static_cast<size_t>(cloth));
  if (c.is_held.at(static_cast<size_t>(node))) return;
  c.body->setMass(node, 0);
  c.body->m_nodes[node].m_v = btVector3(0, 0, 0);
  c.is_held[static_cast<size_t>(node)] = 1;
  c.steered[static_cast<size_t>(node)] = 0;
  c.factorised = false;
}

void ClothWorld::release(int cloth, int node) {
  Cloth& c = *cloths_.at(static_cast<size_t>(cloth));
  if (!c.is_held.at(static_cast<size_t>(node))) return;
  c.body->setMass(node, btScalar(1.0 / c.inverse_mass[static_cast<size_t>(node)]));
  c.is_held[static_cast<size_t>(node)] = 0;
  c.factorised = false;
}

bool ClothWorld::held(int cloth, int node) const {
  return cloths_.at(static_cast<size_t>(cloth))->is_held.at(static_cast<size_t>(node)) != 0;
}

void ClothWorld::steer(int cloth, int node, const cv::Vec3d& target) {
  Cloth& c = *cloths_.at(static_cast<size_t>(cloth));
  if (!c.is_held.at(static_cast<size_t>(node)))
    throw std::logic_error("ClothWorld::steer: node " + std::to_string(node) + " is not held");
  c.steered[static_cast<size_t>(node)] = 1;
  c.target[static_cast<size_t>(node)] = target;
}

void ClothWorld::step() {
  const double dt = settings_.time_step_s;
  for (auto& c : cloths_) {
    if (!c->factorised) c->factorise(dt);
    // Bullet moves every node by its velocity, held ones too (they only ignore forces), so a
    // held node is moved by giving it the velocity that takes it to its target at the end of
    // this step, and none when it has no target.
    btSoftBody::tNodeArray& nodes = c->body->m_nodes;
    for (int i = 0; i < nodes.size(); ++i) {
      if (!c->is_held[static_cast<size_t>(i)]) continue;
      nodes[i].m_v = c->steered[static_cast<size_t>(i)] ? (bt(c->target[static_cast<size_t>(i)]) - nodes[i].m_x) / btScalar(dt)
                                                        : btVector3(0, 0, 0);
      c->steered[static_cast<size_t>(i)] = 0;
    }
  }
  bullet_->world.stepSimulation(btScalar(dt), 1, btScalar(dt));
  // Bullet's soft bodies collide with other bodies but not with themselves (its cluster
  // self-collision, CL_SELF, found no contact in these scenes), so the cloth keeps its
  // thickness here, on the positions the step leaves after its links are solved. Kept before
  // them (in the world's post-tick callback) the links pulled the layers back together each
  // step and the cloth trembled by 3 to 4 mm a view.
  keep_thickness();
  keep_out_of_solids();
  simulated_s_ += dt;
}

// Bullet's soft-rigid contact samples a body's distance on a grid a quarter metre wide: nodes
// near a table's edge sank into it and through. A solid here is exact: a free node inside one
// (grown by a margin of a third of a node spacing) goes out through the nearest face (of a
// cylinder: its side or an end), its speed into the face goes, and friction takes from its speed
// along the face what the impulse allows (Coulomb), so cloth on a table stays put.
void ClothWorld::keep_out_of_solids() {
  for (const auto& c : cloths_) {
    const double margin = node_spacing(c->towel) / 3;
    btSoftBody::tNodeArray& nodes = c->body->m_nodes;
    for (int i = 0; i < nodes.size(); ++i) {
      btSoftBody::Node& n = nodes[i];
      if (n.m_im == 0) continue;
      for (const Solid& solid : solids_) {
        const cv::Vec3d local = solid.rotation.t() * (cv3(n.m_x) - solid.centre);
        const cv::Vec3d reach = solid.half + cv::Vec3d::all(margin);
        cv::Vec3d normal, moved = local;  // in the solid's frame
        if (solid.cylinder) {
          const double r = std::hypot(local[0], local[1]);
          if (r >= reach[0] || std::abs(local[2]) >= reach[2]) continue;
          if (reach[0] - r < reach[2] - std::abs(local[2])) {
            normal = r > 1e-9 ? cv::Vec3d(local[0] / r, local[1] / r, 0) : cv::Vec3d(1, 0, 0);
            moved = cv::Vec3d(normal[0] * reach[0], normal[1] * reach[0], local[2]);
          } else {
            normal = {0, 0, local[2] >= 0 ? 1.0 : -1.0};
            moved[2] = normal[2] * reach[2];
          }
        } else {
          double depth = 1e9;
          int axis = -1;
          for (int a = 0; a < 3; ++a) {
            if (std::abs(local[a]) >= reach[a]) {
              axis = -1;
              break;
            }
            if (reach[a] - std::abs(local[a]) < depth) depth = reach[a] - std::abs(local[a]), axis = a;
          }
          if (axis < 0) continue;
          normal = cv::Vec3d(0, 0, 0);
          normal[axis] = local[axis] >= 0 ? 1 : -1;
          moved[axis] = normal[axis] * reach[axis];
        }
        // Only the pushed part of the position changes (a table's plain box keeps the other
        // coordinates exactly as they are).
        n.m_x += bt(solid.rotation * (moved - local));
        const btVector3 outward = bt(solid.rotation * normal);
        const double into = -outward.dot(n.m_v);
        if (into <= 0) continue;
        n.m_v += outward * btScalar(into);
        const btVector3 along = n.m_v;
        const double slide = along.length();
        if (slide > 0) n.m_v = along * btScalar(std::max(0.0, 1 - settings_.friction * into / slide));
      }
    }
  }
}

// Nodes that are far apart on their cloth (more than two cells), or on two cloths, but nearer
// than the thickness in space are pushed apart (along the layers' normal where they lie in
// layers, else along the line between them), the held ones not at all. A spatial hash of cells
// a thickness wide finds the pairs in linear time. The thickness of two cloths together is the
// larger of theirs.
void ClothWorld::keep_thickness() {
  if (settings_.thickness <= 0 || cloths_.empty()) return;
  double thickness = 0;
  for (const auto& c : cloths_) thickness = std::max(thickness, settings_.thickness * node_spacing(c->towel));
  struct Ref {
    int cloth, node;
  };
  std::vector<Ref> refs;
  for (int c = 0; c < cloths(); ++c)
    for (int i = 0; i < nodes(c); ++i) refs.push_back({c, i});
  const double cell = thickness;
  std::unordered_map<uint64_t, std::vector<int>> grid;
  grid.reserve(refs.size());
  const auto key = [&](long x, long y, long z) {
    return (static_cast<uint64_t>(x & 0x1FFFFF) << 42) | (static_cast<uint64_t>(y & 0x1FFFFF) << 21) |
           static_cast<uint64_t>(z & 0x1FFFFF);
  };
  std::vector<std::array<long, 3>> at(refs.size());
  const auto node = [&](const Ref& r) -> btSoftBody::Node& { return cloths_[static_cast<size_t>(r.cloth)]->body->m_nodes[r.node]; };
  for (size_t i = 0; i < refs.size(); ++i) {
    const btVector3& x = node(refs[i]).m_x;
    at[i] = {std::lround(std::floor(x.x() / cell)), std::lround(std::floor(x.y() / cell)),
             std::lround(std::floor(x.z() / cell))};
    grid[key(at[i][0], at[i][1], at[i][2])].push_back(static_cast<int>(i));
  }
  for (size_t i = 0; i < refs.size(); ++i)
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy)
        for (long dz = -1; dz <= 1; ++dz) {
          const auto found = grid.find(key(at[i][0] + dx, at[i][1] + dy, at[i][2] + dz));
          if (found == grid.end()) continue;
          for (int jj : found->second) {
            const size_t j = static_cast<size_t>(jj);
            if (j <= i) continue;
            const Ref& ri = refs[i];
            const Ref& rj = refs[j];
            if (ri.cloth == rj.cloth) {
              const int nx = cloths_[static_cast<size_t>(ri.cloth)]->nx;
              if (std::abs(ri.node % nx - rj.node % nx) <= 2 && std::abs(ri.node / nx - rj.node / nx) <= 2) continue;
            }
            btSoftBody::Node& a = node(ri);
            btSoftBody::Node& b = node(rj);
            const btVector3 d = b.m_x - a.m_x;
            const double dist = d.length();
            if (dist >= thickness || dist < 1e-9) continue;
            const double wa = a.m_im, wb = b.m_im;
            if (wa + wb == 0) continue;
            // Apart along the layers' normal (the two nodes' normals turned towards each other,
            // averaged), not along the line between them: two layers offset sideways were
            // pushed sideways too, and a towel folded on a table crept 1.5 to 2.5 cm between
            // steps. The line only where the normals say nothing (an edge, a crumple).
            const btVector3 line = d / btScalar(dist);
            const btVector3 na = a.m_n.dot(line) >= 0 ? a.m_n : -a.m_n, nb = b.m_n.dot(line) >= 0 ? b.m_n : -b.m_n;
            const btVector3 both = na + nb;
            const bool layered = both.length() > 0.5 && both.dot(line) > 0.3;
            const btVector3 normal = layered ? both.normalized() : line;
            const btVector3 push = normal * btScalar((thickness - dist) / (wa + wb));
            a.m_x -= push * btScalar(wa);
            b.m_x += push * btScalar(wb);
            // An inelastic contact: the speed at which the two close on each other goes.
            // The positions' push adds none (Bullet's next step moves each node on from where
            // it is now by its velocity), so a resting contact does not tremble.
            const double closing = (b.m_v - a.m_v).dot(normal);
            if (closing < 0) {
              const btVector3 impulse = normal * btScalar(closing / (wa + wb));
              a.m_v += impulse * btScalar(wa);
              b.m_v -= impulse * btScalar(wb);
            }
            ++self_contacts_;
          }
        }
}

uint64_t ClothWorld::self_contacts() const { return self_contacts_; }

double ClothWorld::max_speed() const {
  double fastest = 0;
  for (const auto& c : cloths_)
    for (int i = 0; i < c->body->m_nodes.size(); ++i)
      if (c->body->m_nodes[i].m_im > 0) fastest = std::max(fastest, static_cast<double>(c->body->m_nodes[i].m_v.length()));
  return fastest;
}

double ClothWorld::mean_speed() const {
  double sum = 0;
  int count = 0;
  for (const auto& c : cloths_)
    for (int i = 0; i < c->body->m_nodes.size(); ++i, ++count) sum += c->body->m_nodes[i].m_v.length();
  return count > 0 ? sum / count : 0;
}

ClothMesh ClothWorld::mesh(int cloth) const {
  const Cloth& c = *cloths_.at(static_cast<size_t>(cloth));
  const btSoftBody& body = *c.body;
  ClothMesh m;
  m.positions.reserve(static_cast<size_t>(body.m_nodes.size()));
  for (int i = 0; i < body.m_nodes.size(); ++i) m.positions.push_back(cv3(body.m_nodes[i].m_x));
  m.uv = c.uv;
  const btSoftBody::Node* first = &body.m_nodes[0];
  for (int f = 0; f < body.m_faces.size(); ++f) {
    const btSoftBody::Face& face = body.m_faces[f];
    m.triangles.emplace_back(static_cast<int>(face.m_n[0] - first), static_cast<int>(face.m_n[1] - first),
                             static_cast<int>(face.m_n[2] - first));
  }
  m.corner_nodes = {0, c.nx - 1, c.nx * c.ny - 1, (c.ny - 1) * c.nx};
  for (int i = 0; i < body.m_nodes.size(); ++i)
    if (c.is_held[static_cast<size_t>(i)]) m.held_nodes.push_back(i);
  return m;
}

}  // namespace graspflow::sim
