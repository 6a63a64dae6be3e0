#include "stages/segment/table.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "engine/registry.h"
#include "stages/opencv_threads.h"
#include "stages/segment/chroma_key.h"

namespace graspflow::vision {

namespace {

/// CIE Lab as floats (L 0..100, a and b about -127..127), by OpenCV's 8-bit conversion (a table
/// lookup: ten times the float conversion's speed) scaled back; its steps of 0.4 in L and 1 in a
/// and b are below the sensor's noise.
cv::Mat to_lab(const cv::Mat& bgr) {
  cv::Mat lab8, lab;
  cv::cvtColor(bgr, lab8, cv::COLOR_BGR2Lab);
  lab8.convertTo(lab, CV_32FC3);
  lab = lab.reshape(1, lab.rows * lab.cols);
  lab.col(0) *= 100.0 / 255;
  lab.col(1) -= 128;
  lab.col(2) -= 128;
  return lab.reshape(3, bgr.rows);
}

}  // namespace

Result<TableColours> TableColours::learn(const cv::Mat& image, const cv::Mat& where, int components) {
  return learn_lab(to_lab(image), where, components);
}

cv::Mat TableColours::distance2(const cv::Mat& bgr) const { return distance2_lab(to_lab(bgr)); }

Result<TableColours> TableColours::learn_lab(const cv::Mat& lab, const cv::Mat& where, int components) {
  std::vector<cv::Vec3d> samples;
  // At most about 5000 samples: EM's cost grows with them, the colours do not.
  const size_t total = where.empty() ? lab.total() : static_cast<size_t>(cv::countNonZero(where));
  const int every = std::max<int>(1, static_cast<int>(total / 5000));
  int seen = 0;
  for (int y = 0; y < lab.rows; ++y)
    for (int x = 0; x < lab.cols; ++x)
      if ((where.empty() || where.at<uchar>(y, x)) && seen++ % every == 0) samples.push_back(lab.at<cv::Vec3f>(y, x));
  if (static_cast<int>(samples.size()) < 20 * components)
    return Status::error("too few table pixels to learn its colours from: " + std::to_string(samples.size()));
  // EM for a mixture of `components` Gaussians with full covariances, started from the samples
  // split by lightness into equal groups (wood's light and dark grain), so that it is
  // deterministic; OpenCV's cv::ml::EM took 1.7 s on 20000 samples here, this a few ms.
  const int k = components, n = static_cast<int>(samples.size());
  std::sort(samples.begin(), samples.end(), [](const cv::Vec3d& a, const cv::Vec3d& b) { return a[0] < b[0]; });
  std::vector<double> weight(k, 1.0 / k);
  std::vector<cv::Vec3d> mean(k);
  std::vector<cv::Matx33d> cov(k);
  std::vector<double> resp(static_cast<size_t>(n) * k);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < k; ++c) resp[static_cast<size_t>(i) * k + c] = (i * k / n == c) ? 1 : 0;
  double previous = -1e300;
  for (int iteration = 0; iteration < 100; ++iteration) {
    // M step: weights, means and covariances from the responsibilities (a floor of 1 on each
    // variance: a flat table would otherwise make a spike no sensor noise fits).
    for (int c = 0; c < k; ++c) {
      double sum = 0;
      cv::Vec3d m(0, 0, 0);
      for (int i = 0; i < n; ++i) {
        const double r = resp[static_cast<size_t>(i) * k + c];
        sum += r;
        m += r * samples[i];
      }
      sum = std::max(sum, 1e-9);
      m /= sum;
      cv::Matx33d s = cv::Matx33d::zeros();
      for (int i = 0; i < n; ++i) {
        const cv::Vec3d d = samples[i] - m;
        s += resp[static_cast<size_t>(i) * k + c] * (d * d.t());
      }
      s *= 1.0 / sum;
      for (int j = 0; j < 3; ++j) s(j, j) += 1.0;
      weight[c] = sum / n;
      mean[c] = m;
      cov[c] = s;
    }
    // E step, and the log-likelihood to stop on.
    std::vector<cv::Matx33d> inv(k);
    std::vector<double> norm(k);
    for (int c = 0; c < k; ++c) {
      inv[c] = cov[c].inv();
      norm[c] = std::log(weight[c]) - 0.5 * std::log(std::max(1e-300, cv::determinant(cov[c]))) -
                1.5 * std::log(2 * CV_PI);
    }
    double likelihood = 0;
    for (int i = 0; i < n; ++i) {
      double top = -1e300;
      double* r = &resp[static_cast<size_t>(i) * k];
      for (int c = 0; c < k; ++c) {
        const cv::Vec3d d = samples[i] - mean[c];
        r[c] = norm[c] - 0.5 * d.dot(inv[c] * d);
        top = std::max(top, r[c]);
      }
      double sum = 0;
      for (int c = 0; c < k; ++c) sum += r[c] = std::exp(r[c] - top);
      for (int c = 0; c < k; ++c) r[c] /= sum;
      likelihood += top + std::log(sum);
    }
    if (likelihood - previous < 1e-6 * std::abs(likelihood)) break;
    previous = likelihood;
  }
  TableColours out;
  for (int c = 0; c < k; ++c) {
    out.means_.push_back(mean[c]);
    out.inverse_.push_back(cov[c].inv());
  }
  return out;
}

cv::Mat TableColours::distance2_lab(const cv::Mat& lab) const {
  // The quadratic forms in float, each inverse's six distinct terms unrolled: a megapixel a few
  // milliseconds.
  struct Form {
    float m0, m1, m2, a00, a11, a22, a01, a02, a12;
  };
  std::vector<Form> forms;
  for (size_t c = 0; c < means_.size(); ++c) {
    const cv::Matx33d& q = inverse_[c];
    forms.push_back({static_cast<float>(means_[c][0]), static_cast<float>(means_[c][1]),
                     static_cast<float>(means_[c][2]), static_cast<float>(q(0, 0)), static_cast<float>(q(1, 1)),
                     static_cast<float>(q(2, 2)), static_cast<float>(q(0, 1) + q(1, 0)),
                     static_cast<float>(q(0, 2) + q(2, 0)), static_cast<float>(q(1, 2) + q(2, 1))});
  }
  cv::Mat out(lab.size(), CV_32F);
  for (int y = 0; y < lab.rows; ++y) {
    const cv::Vec3f* p = lab.ptr<cv::Vec3f>(y);
    float* o = out.ptr<float>(y);
    for (int x = 0; x < lab.cols; ++x) {
      float best = 1e30f;
      for (const Form& f : forms) {
        const float d0 = p[x][0] - f.m0, d1 = p[x][1] - f.m1, d2 = p[x][2] - f.m2;
        const float v = f.a00 * d0 * d0 + f.a11 * d1 * d1 + f.a22 * d2 * d2 + f.a01 * d0 * d1 + f.a02 * d0 * d2 +
                        f.a12 * d1 * d2;
        best = std::min(best, v);
      }
      o[x] = best;
    }
  }
  return out;
}

Contract TableSegment::contract() {
  Contract c("segment.table", "A garment spread on a table (wood grain or plain) by what does not fit the table's colours");
  c.implements("source 003, section 4.2 (segmentation of the spread garment by colour)");
  c.input<Image>("image", "the camera image, from above");
  c.output<Foreground>("foreground", "mask, box, boundary points, share and confidence; nothing when nothing is found");
  c.settings<Settings>();
  DebugImages::declare(c);
  return c;
}

void TableSegment::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::table, "table", "", "a photograph of the empty table to learn from; empty: each image's border");
  s.add(&Settings::border, "border", "", "the border band's share of the image's width and height").range(0.005, 0.3);
  s.add(&Settings::components, "components", "", "Gaussians in the table's colour model").range(1, 8);
  s.add(&Settings::threshold, "threshold", "", "the squared Mahalanobis distance beyond which a pixel is garment")
      .range(1, 1e4);
  s.add(&Settings::morph_px, "morph_px", "px", "the opening and closing that clean the mask").range(0, 200);
  s.add(&Settings::blur_px, "blur_px", "px", "a Gaussian's sigma over the image before its colours are judged")
      .range(0, 20);
  s.add(&Settings::scale, "scale", "", "segment at this scale of the image").range(0.1, 1);
}

Status TableSegment::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  use_engine_threads_only();
  if (!settings_.table.empty()) {
    const cv::Mat image = cv::imread(settings_.table, cv::IMREAD_COLOR);
    if (image.empty()) return Status::error("table '" + settings_.table + "': cannot read it as an image");
    auto learned = learn_table(image, {}, settings_);
    if (!learned) return Status::error("table '" + settings_.table + "': " + learned.message());
    table_ = *learned;
  }
  return debug_.open(p);
}

namespace {

/// The image at the working scale, blurred: against the sensor's noise and a weave's finest
/// texture, which would otherwise leave single pixels of a garment inside the table's colours;
/// little enough to keep a narrow slit open.
cv::Mat prepared(const cv::Mat& bgr, const TableSegment::Settings& s) {
  cv::Mat small;
  cv::resize(bgr, small, cv::Size(), s.scale, s.scale, cv::INTER_AREA);
  if (s.blur_px > 0) cv::GaussianBlur(small, small, cv::Size(0, 0), s.blur_px * s.scale);
  return small;
}

}  // namespace

Result<TableColours> TableSegment::learn_table(const cv::Mat& photo, const cv::Mat& where, const Settings& s) {
  cv::Mat at_scale;
  if (!where.empty()) cv::resize(where, at_scale, cv::Size(), s.scale, s.scale, cv::INTER_NEAREST);
  return TableColours::learn(prepared(photo, s), at_scale, static_cast<int>(s.components));
}

Result<cv::Mat> TableSegment::segment(const cv::Mat& bgr, const TableColours* table, const Settings& s,
                                      double* confidence, cv::Mat* distance) {
  const cv::Mat small = prepared(bgr, s);
  std::optional<TableColours> own;
  const cv::Mat lab = to_lab(small);
  if (!table) {
    const int bx = std::max(2, static_cast<int>(std::lround(small.cols * s.border)));
    const int by = std::max(2, static_cast<int>(std::lround(small.rows * s.border)));
    cv::Mat band(small.size(), CV_8U, cv::Scalar(255));
    band(cv::Rect(bx, by, std::max(0, small.cols - 2 * bx), std::max(0, small.rows - 2 * by))).setTo(0);
    auto learned = TableColours::learn_lab(lab, band, static_cast<int>(s.components));
    if (!learned) return learned.status();
    own = *learned;
    table = &*own;
  }
  const cv::Mat d2 = table->distance2_lab(lab);
  if (distance) *distance = d2;
  cv::Mat mask = d2 > s.threshold;
  const int morph = std::max(1, static_cast<int>(std::lround(s.morph_px * s.scale)));
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * morph + 1, 2 * morph + 1));
  // Opened against the table's stray pixels; closed by the smallest kernel only, as a wider one
  // would bridge the narrow slit between a pair of trousers' legs (holes are filled below).
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3)));
  // The largest part, its holes filled (a pattern may match the table in places).
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  cv::Mat out(bgr.size(), CV_8U, cv::Scalar(0));
  if (confidence) *confidence = 0;
  if (contours.empty()) return out;
  size_t best = 0;
  for (size_t i = 1; i < contours.size(); ++i)
    if (cv::contourArea(contours[i]) > cv::contourArea(contours[best])) best = i;
  mask.setTo(0);
  cv::drawContours(mask, contours, static_cast<int>(best), cv::Scalar(255), cv::FILLED);
  if (confidence)
    *confidence = static_cast<double>(cv::countNonZero((d2 > 4 * s.threshold) & mask)) /
                  std::max(1, cv::countNonZero(mask));
  cv::Mat up;
  cv::resize(mask, up, bgr.size(), 0, 0, cv::INTER_LINEAR);
  out = up > 127;
  return out;
}

Status TableSegment::process(FrameContext& frame) {
  const Image& image = frame.in<Image>("image");
  if (image.bgr.empty()) return Status::error("empty image");
  Foreground fg;
  cv::Mat distance;
  auto mask = segment(image.bgr, table_ ? &*table_ : nullptr, settings_, &fg.confidence,
                      debug_.enabled() ? &distance : nullptr);
  if (!mask) return mask.status();
  fg.mask = *mask;
  const int area = cv::countNonZero(fg.mask);
  fg.share = static_cast<double>(area) / static_cast<double>(fg.mask.total());
  plausibility_.check(frame.seq(), fg.share, "every pixel fits the table's colours");
  if (debug_.enabled()) {
    cv::Mat shown;
    cv::min(distance * (255.0 / (4 * settings_.threshold)), 255, shown);
    shown.convertTo(shown, CV_8U);
    debug_.png("distance", frame.seq(), shown);
    debug_.png("mask", frame.seq(), fg.mask);
  }
  if (area == 0) return Status::ok();
  ChromaKeySegment::outline(fg, ChromaKeySegment::Settings{}.smooth_px);
  frame.out("foreground", std::move(fg));
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::TableSegment)
