// flow.farneback: Farneback's polynomial-expansion flow in both directions, as an alternative
// to flow.dis with the same ports (two_way.h).
//
// Parameters beyond two_way.h (OpenCV's calcOpticalFlowFarneback):
//   pyr_scale double (0.5), levels int (5), winsize int px (15), iterations int (5),
//   poly_n int px (7), poly_sigma double (1.5)
#pragma once

#include "stages/flow/two_way.h"

namespace graspflow::vision {

class FarnebackFlow : public TwoWayFlow {
 public:
  struct Settings {
    double pyr_scale = 0.5;
    int64_t levels = 5;
    int64_t winsize = 15;
    int64_t iterations = 5;
    int64_t poly_n = 7;
    double poly_sigma = 1.5;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;

 protected:
  cv::Mat flow(const cv::Mat& from, const cv::Mat& to) const override;

 private:
  Settings settings_;
};

}  // namespace graspflow::vision
