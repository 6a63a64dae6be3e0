// flow.deepflow: DeepFlow (Weinzaepfel et al. 2013, OpenCV contrib's optflow), a variational
// flow with a descriptor-matching term, in both directions, with the ports of flow.dis
// (two_way.h). Source 000 used a variational flow [20]; this is the closest one OpenCV has on
// the CPU. Its round trips are several times tighter than DIS's on the towel's outline
// (docs/evaluation.md), at about 30 times its cost: an option for accuracy studies, not the
// default.
#pragma once

#include "stages/flow/two_way.h"

namespace graspflow::vision {

class DeepFlow : public TwoWayFlow {
 public:
  static Contract contract();

 protected:
  cv::Mat flow(const cv::Mat& from, const cv::Mat& to) const override;
};

}  // namespace graspflow::vision
