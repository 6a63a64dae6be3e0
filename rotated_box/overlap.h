// How much two rotated boxes overlap, in the measures source 004 compares (section III-B, Eq. 6
// and 7, Algorithm 1, Fig. 4): ArIoU (Liu et al.'s angle-related IoU), RIoU (source 004's),
// their generalised forms GArIoU and GRIoU (after Rezatofighi et al.'s GIoU) and the losses
// L = 1 - G; beside them the exact IoU of the two rectangles by polygon intersection and the
// exact GIoU (enclosed by the convex hull of both), for comparison.
//
// Algorithm 1 step by step, for a predicted box P and a truth G:
//   1. R1: both boxes turned by -theta_G about the origin, so that G is horizontal (its angle 0)
//      and P keeps its place relative to G (angle theta_P - theta_G);
//   2. R2: P's angle set to 0, its centre and sides kept: two horizontal rectangles P', G';
//   3-6. the areas A_P and A_G, the intersection I of P' and G', the smallest horizontal box E
//      enclosing both;
//   7. ArIoU = I / U |cos(d)|, RIoU = I / U |1 - sin(d)|, U = A_P + A_G - I, d the angle between
//      the boxes;
//   8. GArIoU = ArIoU - (E - U) / E, GRIoU = RIoU - (E - U) / E;
//   9. L_GArIoU = 1 - GArIoU, L_GRIoU = 1 - GRIoU.
// Three places where the listing is taken as its text means rather than as it is printed: step
// 1 prints y1 of G with sin where the rotation has cos (a typo: with it G would not stay put);
// step 7 prints (A_P + A_G - I) / (A_P + A_G), which is not an overlap at all (it is 1 for
// disjoint boxes), where Eq. 6 and 7 have the intersection over the union; and the angle d is
// taken as its magnitude folded into [0, pi/2] (a rectangle turned by a half turn is the same
// rectangle), where the listing's sin(theta_P - theta_G) would score a box turned one way by 90
// degrees 0 and the other way 2. The area term of ArIoU and RIoU is then the same (P' is Eq. 6's
// A-hat seen in G's frame); they differ only in how they punish the angle, RIoU far faster near
// 0 (Fig. 4). Neither is symmetric: the truth's frame is the one the prediction is turned into.
//
// One template does the arithmetic for two kinds of number: double (evaluation, non-maximum
// suppression, the stage) and, in detector/, libtorch's tensors (the losses the training
// differentiates, one element per box pair), through Math<T>.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "rotated_box/box.h"

namespace graspflow::rotated_box {

/// The few functions the overlaps need, for a kind of number T.
template <class T>
struct Math;

template <>
struct Math<double> {
  static double max(double a, double b) { return std::max(a, b); }
  static double min(double a, double b) { return std::min(a, b); }
  static double cos(double a) { return std::cos(a); }
  static double sin(double a) { return std::sin(a); }
  static double abs(double a) { return std::abs(a); }
  static double round(double a) { return std::round(a); }
};

template <class T>
struct Overlaps {
  T ariou, riou;    ///< Eq. 6 and Eq. 7
  T gariou, griou;  ///< step 8
  T area_iou;       ///< I / U of the two horizontal rectangles of step 2 (no angle term)
};

/// |theta_P - theta_G| folded into [0, pi/2].
template <class T, class M = Math<T>>
T angle_between(const T& theta_p, const T& theta_g) {
  const T d = theta_p - theta_g;
  return M::abs(d - std::numbers::pi * M::round(d / std::numbers::pi));
}

/// Algorithm 1 for a predicted box and a truth.
template <class T, class M = Math<T>>
Overlaps<T> overlaps(const BoxOf<T>& p, const BoxOf<T>& g) {
  // 1-2. R1 turns both centres into G's frame; R2 lays P' horizontal there.
  const T c = M::cos(g.theta), s = M::sin(g.theta);
  const T px = p.x * c + p.y * s, py = -p.x * s + p.y * c;
  const T gx = g.x * c + g.y * s, gy = -g.x * s + g.y * c;
  // 3-4.
  const T area_p = p.w * p.h, area_g = g.w * g.h;
  const T p_x0 = px - p.w / 2, p_x1 = px + p.w / 2, p_y0 = py - p.h / 2, p_y1 = py + p.h / 2;
  const T g_x0 = gx - g.w / 2, g_x1 = gx + g.w / 2, g_y0 = gy - g.h / 2, g_y1 = gy + g.h / 2;
  // 5. The intersection.
  const T zero = p_x0 * 0;
  const T iw = M::max(M::min(p_x1, g_x1) - M::max(p_x0, g_x0), zero);
  const T ih = M::max(M::min(p_y1, g_y1) - M::max(p_y0, g_y0), zero);
  const T intersection = iw * ih;
  // 6. The smallest enclosing horizontal box.
  const T enclosing = (M::max(p_x1, g_x1) - M::min(p_x0, g_x0)) * (M::max(p_y1, g_y1) - M::min(p_y0, g_y0));
  // 7-8.
  const T union_area = area_p + area_g - intersection;
  const T area_iou = intersection / union_area;
  const T d = angle_between<T, M>(p.theta, g.theta);
  const T ariou = area_iou * M::abs(M::cos(d));
  const T riou = area_iou * M::abs(1 - M::sin(d));
  const T spare = (enclosing - union_area) / enclosing;
  return {ariou, riou, ariou - spare, riou - spare, area_iou};
}

/// Step 9.
template <class T, class M = Math<T>>
T loss_gariou(const BoxOf<T>& p, const BoxOf<T>& g) {
  return 1 - overlaps<T, M>(p, g).gariou;
}
template <class T, class M = Math<T>>
T loss_griou(const BoxOf<T>& p, const BoxOf<T>& g) {
  return 1 - overlaps<T, M>(p, g).griou;
}

inline double ariou(const Box& p, const Box& g) { return overlaps(p, g).ariou; }
inline double riou(const Box& p, const Box& g) { return overlaps(p, g).riou; }
inline double gariou(const Box& p, const Box& g) { return overlaps(p, g).gariou; }
inline double griou(const Box& p, const Box& g) { return overlaps(p, g).griou; }

/// The exact IoU of the two rectangles: their intersection polygon (OpenCV's
/// rotatedRectangleIntersection) over their union.
double exact_iou(const Box& a, const Box& b);
/// The exact GIoU: exact IoU - (C - U) / C, with C the area of the convex hull of both boxes.
double exact_giou(const Box& a, const Box& b);

/// A truth this nearly square (long side over short side below it) has no angle of its own: an
/// upright can seen from above, a cup without its handle in view. Its long side is whichever the
/// rendering's rounding made longer, so `overlap` measures a prediction against it both ways (as
/// it is, and a quarter turn on with its sides swapped, which is the same rectangle) and keeps
/// the better: without it a perfect box round an upright can scored RIoU 0 half the time. This is
/// this project's, not source 004's.
constexpr double kSquareRatio = 1.15;
inline bool nearly_square(const Box& b) { return b.w < kSquareRatio * b.h; }
/// The same rectangle, described a quarter turn on: sides swapped.
inline Box quarter_turned(const Box& b) { return {b.x, b.y, b.h, b.w, b.theta + std::numbers::pi / 2}; }

/// Which measure matches a detection to a truth, or suppresses a weaker detection.
enum class Measure { riou, ariou, iou };
/// "riou", "ariou", "iou".
const char* measure_name(Measure m);
/// The measure of that name, or false.
bool parse_measure(const std::string& name, Measure& m);
/// The measure of predicted `p` against truth `g` (for a nearly square `g`, the better of `p`
/// and its quarter turn).
double overlap(Measure m, const Box& p, const Box& g);

}  // namespace graspflow::rotated_box
