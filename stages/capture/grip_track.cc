#include "stages/capture/grip_track.h"

#include <algorithm>
#include <fstream>
#include <sstream>

namespace graspflow::vision {

Result<GripTrack> GripTrack::read(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Status::error(path + ": cannot read the grip track");
  GripTrack track;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string frame_word, x_word, y_word, extra;
    if (!(words >> frame_word)) continue;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    Key key{};
    try {
      size_t used = 0;
      key.frame = std::stoll(frame_word, &used);
      if (used != frame_word.size() || key.frame < 0) throw std::invalid_argument("frame");
      if (!(words >> x_word)) return Status::error(where + "expected 'FRAME X_PX Y_PX' or 'FRAME -'");
      if (x_word != "-") {
        if (!(words >> y_word)) return Status::error(where + "expected 'FRAME X_PX Y_PX' or 'FRAME -'");
        size_t ux = 0, uy = 0;
        const float x = std::stof(x_word, &ux), y = std::stof(y_word, &uy);
        if (ux != x_word.size() || uy != y_word.size()) throw std::invalid_argument("position");
        key.grip = cv::Point2f(x, y);
      }
    } catch (const std::exception&) {
      return Status::error(where + "'" + line + "' is not 'FRAME X_PX Y_PX' or 'FRAME -'");
    }
    if (words >> extra) return Status::error(where + "unexpected '" + extra + "' after the grip");
    if (!track.keys_.empty() && key.frame <= track.keys_.back().frame)
      return Status::error(where + "frame " + std::to_string(key.frame) + " does not follow frame " +
                           std::to_string(track.keys_.back().frame) + ": the lines must be in increasing frame order");
    track.keys_.push_back(key);
  }
  if (track.keys_.empty()) return Status::error(path + ": the grip track has no line");
  return track;
}

std::optional<cv::Point2f> GripTrack::at(int64_t frame) const {
  auto next = std::upper_bound(keys_.begin(), keys_.end(), frame, [](int64_t f, const Key& k) { return f < k.frame; });
  if (next == keys_.begin()) return std::nullopt;
  const Key& key = *std::prev(next);
  if (!key.grip || next == keys_.end() || !next->grip) return key.grip;
  const float t = static_cast<float>(frame - key.frame) / static_cast<float>(next->frame - key.frame);
  return *key.grip + t * (*next->grip - *key.grip);
}

}  // namespace graspflow::vision
