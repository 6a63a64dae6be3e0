#include "stages/grasp/collision.h"

#include <ccd/ccd.h>

namespace graspflow::vision {

cv::Vec3d Box::support(const cv::Vec3d& dir) const {
  cv::Vec3d p = center;
  for (int i = 0; i < 3; ++i) {
    const cv::Vec3d axis(axes(0, i), axes(1, i), axes(2, i));
    p += (axis.dot(dir) >= 0 ? half[i] : -half[i]) * axis;
  }
  return p;
}

std::vector<cv::Vec3d> Box::vertices() const {
  std::vector<cv::Vec3d> out;
  for (int k = 0; k < 8; ++k) {
    cv::Vec3d p = center;
    for (int i = 0; i < 3; ++i) {
      const cv::Vec3d axis(axes(0, i), axes(1, i), axes(2, i));
      p += ((k >> i) & 1 ? half[i] : -half[i]) * axis;
    }
    out.push_back(p);
  }
  return out;
}

namespace {

void box_support(const void* obj, const ccd_vec3_t* dir, ccd_vec3_t* out) {
  const cv::Vec3d p = static_cast<const Box*>(obj)->support({dir->v[0], dir->v[1], dir->v[2]});
  ccdVec3Set(out, p[0], p[1], p[2]);
}

void box_center(const void* obj, ccd_vec3_t* out) {
  const cv::Vec3d& c = static_cast<const Box*>(obj)->center;
  ccdVec3Set(out, c[0], c[1], c[2]);
}

}  // namespace

bool intersects(const Box& a, const Box& b, int max_iterations) {
  // Boxes too far apart for their bounding spheres to meet need no GJK.
  if (cv::norm(a.center - b.center) > a.bounding_radius() + b.bounding_radius()) return false;
  ccd_t ccd;
  CCD_INIT(&ccd);
  ccd.support1 = box_support;
  ccd.support2 = box_support;
  ccd.center1 = box_center;
  ccd.center2 = box_center;
  ccd.max_iterations = static_cast<unsigned long>(max_iterations);
  return ccdGJKIntersect(&a, &b, &ccd) != 0;
}

}  // namespace graspflow::vision
