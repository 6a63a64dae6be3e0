#include "sim/render.h"

#include <algorithm>
#include <cmath>

namespace graspflow::sim {

namespace {

constexpr double kNear = 0.05;  // m: triangles closer than this to a camera are not drawn

cv::Vec3d normalised(const cv::Vec3d& v) {
  const double n = cv::norm(v);
  return n > 0 ? v / n : v;
}

// Smooth normals: each node's is the area-weighted sum of its triangles' normals.
std::vector<cv::Vec3d> node_normals(const Surface& s) {
  std::vector<cv::Vec3d> n(s.positions->size(), cv::Vec3d(0, 0, 0));
  for (const cv::Vec3i& t : *s.triangles) {
    const cv::Vec3d& a = (*s.positions)[t[0]];
    const cv::Vec3d face = (((*s.positions)[t[1]] - a).cross((*s.positions)[t[2]] - a));
    for (int k = 0; k < 3; ++k) n[t[k]] += face;
  }
  for (auto& v : n) v = normalised(v);
  return n;
}

cv::Vec3d sample(const cv::Mat& texture, double x, double y) {
  x = std::clamp(x, 0.0, texture.cols - 1.001);
  y = std::clamp(y, 0.0, texture.rows - 1.001);
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const double fx = x - x0, fy = y - y0;
  const auto* r0 = texture.ptr<cv::Vec3b>(y0);
  const auto* r1 = texture.ptr<cv::Vec3b>(y0 + 1);
  cv::Vec3d out;
  for (int c = 0; c < 3; ++c)
    out[c] = (r0[x0][c] * (1 - fx) + r0[x0 + 1][c] * fx) * (1 - fy) + (r1[x0][c] * (1 - fx) + r1[x0 + 1][c] * fx) * fy;
  return out;
}

// Whether a pixel centre exactly on an edge belongs to this triangle: the two triangles that
// share the edge run along it in opposite directions, so exactly one of them takes it.
bool owns_edge(double dx, double dy) { return dy > 0 || (dy == 0 && dx < 0); }

// Which side of the edge from `p` to `q` the pixel centre (x, y) is on, times twice the area.
// Worked out from the same endpoint whichever way the edge runs, so that the two triangles that
// share an edge get exactly opposite values: computed from their own first vertices, rounding
// left a pixel on a long edge outside both (a crack of background across a table top).
double edge_function(const cv::Point2d& p, const cv::Point2d& q, double x, double y) {
  const bool forward = p.x < q.x || (p.x == q.x && p.y < q.y);
  const cv::Point2d& o = forward ? p : q;
  const cv::Point2d d = forward ? q - p : p - q;
  const double w = d.x * (y - o.y) - d.y * (x - o.x);
  return forward ? w : -w;
}

}  // namespace

Rendering render(const std::vector<Surface>& surfaces, const Camera& camera, const Lighting& light,
                 cv::Vec3b background, bool with_uv) {
  Rendering out;
  out.bgr = cv::Mat(camera.size, CV_8UC3, cv::Scalar(background[0], background[1], background[2]));
  out.depth = cv::Mat(camera.size, CV_32F, cv::Scalar(0));
  out.surface = cv::Mat(camera.size, CV_8U, cv::Scalar(0));
  if (with_uv) out.uv = cv::Mat(camera.size, CV_32FC2, cv::Scalar::all(std::nan("")));
  const cv::Vec3d to_light = normalised(light.towards_light);
  const cv::Vec3d eye(camera.eye_x, 0, 0);

  for (size_t si = 0; si < surfaces.size(); ++si) {
    const Surface& s = surfaces[si];
    const std::vector<cv::Vec3d> normals = node_normals(s);
    for (const cv::Vec3i& t : *s.triangles) {
      const cv::Vec3d* p[3] = {&(*s.positions)[t[0]], &(*s.positions)[t[1]], &(*s.positions)[t[2]]};
      if ((*p[0])[2] < kNear || (*p[1])[2] < kNear || (*p[2])[2] < kNear) continue;
      cv::Point2d q[3];
      for (int k = 0; k < 3; ++k) q[k] = camera.project(*p[k]);
      int order[3] = {0, 1, 2};
      double area = (q[1].x - q[0].x) * (q[2].y - q[0].y) - (q[1].y - q[0].y) * (q[2].x - q[0].x);
      if (area == 0) continue;
      if (area < 0) std::swap(order[1], order[2]), area = -area;
      const cv::Point2d a = q[order[0]], b = q[order[1]], c = q[order[2]];
      const int x_lo = std::max(0, static_cast<int>(std::ceil(std::min({a.x, b.x, c.x}))));
      const int x_hi = std::min(camera.size.width - 1, static_cast<int>(std::floor(std::max({a.x, b.x, c.x}))));
      const int y_lo = std::max(0, static_cast<int>(std::ceil(std::min({a.y, b.y, c.y}))));
      const int y_hi = std::min(camera.size.height - 1, static_cast<int>(std::floor(std::max({a.y, b.y, c.y}))));
      if (x_lo > x_hi || y_lo > y_hi) continue;
      // Per vertex (in `order`): 1/z, and the attributes divided by z, for perspective correction.
      double inv_z[3];
      cv::Vec2d uv_z[3];
      cv::Vec3d n_z[3];
      for (int k = 0; k < 3; ++k) {
        const int v = order[k];
        inv_z[k] = 1.0 / (*p[v])[2];
        uv_z[k] = s.uv ? (*s.uv)[t[v]] * inv_z[k] : cv::Vec2d(0, 0);
        n_z[k] = normals[t[v]] * inv_z[k];
      }
      const cv::Point2d e[3] = {c - b, a - c, b - a};  // edge k is opposite vertex k
      const cv::Point2d from[3] = {b, c, a}, to[3] = {c, a, b};
      // A plain triangle whose corners share one normal (a box's face) has one colour: the
      // plane faces the camera the same way all over, so it is shaded once, not per pixel.
      const cv::Vec3d& n0 = normals[t[0]];
      const bool flat = !s.uv && n0.dot(normals[t[1]]) > 1 - 1e-12 && n0.dot(normals[t[2]]) > 1 - 1e-12;
      cv::Vec3b flat_bgr;
      if (flat) {
        const cv::Vec3d centre = (*p[0] + *p[1] + *p[2]) / 3.0;
        const cv::Vec3d n = n0.dot(centre - eye) > 0 ? -n0 : n0;
        const double shade = light.ambient + light.diffuse * std::max(0.0, n.dot(to_light));
        for (int ch = 0; ch < 3; ++ch) flat_bgr[ch] = cv::saturate_cast<uchar>(s.colour[ch] * shade);
      }
      for (int y = y_lo; y <= y_hi; ++y) {
        auto* bgr = out.bgr.ptr<cv::Vec3b>(y);
        auto* depth = out.depth.ptr<float>(y);
        auto* id = out.surface.ptr<uchar>(y);
        auto* seen_uv = with_uv ? out.uv.ptr<cv::Vec2f>(y) : nullptr;
        for (int x = x_lo; x <= x_hi; ++x) {
          double w[3];
          bool inside = true;
          for (int k = 0; k < 3 && inside; ++k) {
            w[k] = edge_function(from[k], to[k], x, y);
            inside = w[k] > 0 || (w[k] == 0 && owns_edge(e[k].x, e[k].y));
          }
          if (!inside) continue;
          const double l0 = w[0] / area, l1 = w[1] / area, l2 = w[2] / area;
          const double iz = l0 * inv_z[0] + l1 * inv_z[1] + l2 * inv_z[2];
          const double z = 1.0 / iz;
          if (depth[x] != 0 && z >= depth[x]) continue;
          depth[x] = static_cast<float>(z);
          id[x] = static_cast<uchar>(si + 1);
          if (flat) {
            bgr[x] = flat_bgr;
            if (seen_uv) seen_uv[x] = cv::Vec2f(std::nanf(""), std::nanf(""));
            continue;
          }
          cv::Vec3d n = normalised((n_z[0] * l0 + n_z[1] * l1 + n_z[2] * l2) * z);
          const cv::Vec3d point((x - camera.cx) * z / camera.focal_px + eye[0], (y - camera.cy) * z / camera.focal_px,
                                z);
          if (n.dot(point - eye) > 0) n = -n;  // the side facing the camera
          const double shade = light.ambient + light.diffuse * std::max(0.0, n.dot(to_light));
          cv::Vec3d colour(s.colour[0], s.colour[1], s.colour[2]);
          if (seen_uv) seen_uv[x] = cv::Vec2f(std::nanf(""), std::nanf(""));
          if (s.uv) {
            const cv::Vec2d uv = (uv_z[0] * l0 + uv_z[1] * l1 + uv_z[2] * l2) * z;
            if (seen_uv) seen_uv[x] = cv::Vec2f(static_cast<float>(uv[0]), static_cast<float>(uv[1]));
            if (s.texture) colour = sample(*s.texture, uv[0] * s.texels_per_m, uv[1] * s.texels_per_m);
          }
          for (int ch = 0; ch < 3; ++ch) bgr[x][ch] = cv::saturate_cast<uchar>(colour[ch] * shade);
        }
      }
    }
  }
  return out;
}

void append_box(const cv::Vec3d& centre, const cv::Vec3d& half, double yaw_deg, std::vector<cv::Vec3d>& positions,
                std::vector<cv::Vec3i>& triangles) {
  const double r = yaw_deg * 3.14159265358979323846 / 180, c = std::cos(r), s = std::sin(r);
  const auto corner = [&](int k) {
    const cv::Vec3d o((k & 1 ? 1 : -1) * half[0], (k & 2 ? 1 : -1) * half[1], (k & 4 ? 1 : -1) * half[2]);
    return centre + cv::Vec3d(o[0] * c - o[2] * s, o[1], o[0] * s + o[2] * c);
  };
  // Six faces of two triangles each, every face with its own four nodes so that the smooth
  // normals of render() come out flat; both sides are lit, so the winding does not matter.
  const int faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    const int base = static_cast<int>(positions.size());
    for (int k : f) positions.push_back(corner(k));
    triangles.emplace_back(base, base + 1, base + 2);
    triangles.emplace_back(base, base + 2, base + 3);
  }
}

}  // namespace graspflow::sim
