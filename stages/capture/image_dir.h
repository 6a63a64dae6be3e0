// capture.image_dir: the numbered images of one folder, one frame each, in their numbers' order:
// a camera's stills, or a data set of spread garments (graspflow synth --scene spread_garments
// writes DIR/images/NNNNNN.png).
//
// Files are taken when their name holds a number and ends .png, .jpg or .jpeg (as
// capture.stereo_dir's); two files of one number are an error naming both. A file cut short or
// that does not decode ends the run with an error naming it, after the frames before it went
// through. A frame's index is the file's number.
//
// Parameters:
//   dir     string, the folder (required)
//   frames  int, at most this many frames; 0 for all (default 0)
//   start   int, skip this many files first (default 0)
#pragma once

#include <string>
#include <vector>

#include "engine/stage.h"
#include "stages/payload/image.h"

namespace graspflow::vision {

class ImageDirSource : public Stage {
 public:
  struct Settings {
    std::string dir;
    int64_t frames = 0;
    int64_t start = 0;
    static void declare(SettingList<Settings>& s);
  };
  static Contract contract();
  Status open(const Params& params) override;
  Status process(FrameContext& frame) override;
  std::string report() const override;

 private:
  Settings settings_;
  std::vector<std::string> files_;
  std::vector<long> numbers_;
  size_t next_ = 0, end_ = 0;
};

}  // namespace graspflow::vision
