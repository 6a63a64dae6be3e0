// What a Kinect-like structured-light sensor does to a true depth image: its range, its axial
// noise, its millimetre quantisation, and its holes.
//
// The figures are those measured for the Kinect (v1) by Nguyen, Izadi and Lovell, "Modeling
// Kinect Sensor Noise for Improved 3D Reconstruction and Tracking" (3DIMPVT 2012): axial
// standard deviation sigma_z(z) = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 for surfaces within 60
// degrees of facing the sensor (1.5 mm at 0.8 m, 4.2 mm at 1.65 m, 13.1 mm at 2.9 m), a range
// of 0.5 to 4.5 m. Holes: where depth jumps by more than `edge_jump_m` within a pixel (the
// projector's shadow beside a near edge, where the pattern is not seen), and a sparse random
// dropout. Depth is then written in whole millimetres, as the sensor's 16-bit output is.
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

namespace graspflow::sim {

struct DepthSensorModel {
  double min_m = 0.5, max_m = 4.5;
  double sigma_at_04_m = 0.0012;  ///< axial noise at 0.4 m
  double sigma_quadratic = 0.0019;  ///< per (z - 0.4 m)^2, metres per square metre
  double edge_jump_m = 0.05;        ///< a depth step this large leaves a hole at the near edge's far side
  int edge_hole_px = 2;             ///< how wide the hole beside such a step is
  double dropout = 0.005;           ///< share of other pixels with no reading

  /// sigma_z at depth z, metres.
  double sigma(double z) const { return sigma_at_04_m + sigma_quadratic * (z - 0.4) * (z - 0.4); }
  /// The sensor's reading of `truth` (CV_32F metres, 0 or less for nothing in range): noisy,
  /// holed, quantised to millimetres; 0 where there is no reading. The same for the same seed.
  cv::Mat measure(const cv::Mat& truth, uint64_t seed) const;
};

}  // namespace graspflow::sim
