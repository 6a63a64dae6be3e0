#include "tactile/message.h"

#include <algorithm>
#include <cmath>

namespace graspflow::tactile {

namespace {
std::vector<int16_t> counts(const std::vector<float>& v) {
  std::vector<int16_t> out(v.size());
  std::transform(v.begin(), v.end(), out.begin(),
                 [](float x) { return static_cast<int16_t>(std::clamp(std::lround(x), -32768L, 32767L)); });
  return out;
}
std::vector<float> values(const std::vector<int16_t>& v) { return std::vector<float>(v.begin(), v.end()); }
}  // namespace

graspflow_msgs::tactile_t to_message(const TactileWindow& w, const graspflow_msgs::header_t& header,
                                     const std::string& sensor) {
  graspflow_msgs::tactile_t m;
  m.header = header;
  m.sensor = sensor;
  m.row_hz = w.row_hz;
  m.start_s = w.start_s;
  m.material = w.material;
  m.trial = w.trial;
  m.rows = w.rows();
  m.pdc = counts(w.pdc);
  m.tdc = counts(w.tdc);
  m.tac = counts(w.tac);
  m.pac = counts(w.pac);
  m.pac_count = static_cast<int32_t>(m.pac.size());
  m.electrodes = counts(w.electrodes);
  m.electrode_count = static_cast<int32_t>(m.electrodes.size());
  return m;
}

Result<TactileWindow> from_message(const graspflow_msgs::tactile_t& m) {
  if (!(m.row_hz > 0) || !std::isfinite(m.row_hz) || m.row_hz > 1e5)
    return Status::error("row_hz " + std::to_string(m.row_hz) + " is not a rate (0 to 100000)");
  if (m.rows <= 0) return Status::error("a window of " + std::to_string(m.rows) + " rows");
  const auto rows = static_cast<size_t>(m.rows);
  if (m.pdc.size() != rows || m.tdc.size() != rows || m.tac.size() != rows)
    return Status::error("pdc, tdc and tac must hold one value per row");
  if (m.pac.size() != rows * kPacPerRow)
    return Status::error("pac holds " + std::to_string(m.pac.size()) + " values, not " + std::to_string(kPacPerRow) +
                         " per row (" + std::to_string(rows * kPacPerRow) + ")");
  if (m.electrodes.size() != rows * kElectrodes)
    return Status::error("electrodes holds " + std::to_string(m.electrodes.size()) + " values, not " +
                         std::to_string(kElectrodes) + " per row (" + std::to_string(rows * kElectrodes) + ")");
  if (!std::isfinite(m.start_s)) return Status::error("start_s is not finite");
  TactileWindow w;
  w.source = m.sensor;
  w.material = m.material;
  w.trial = m.trial;
  w.start_s = m.start_s;
  w.row_hz = m.row_hz;
  w.pdc = values(m.pdc);
  w.tdc = values(m.tdc);
  w.tac = values(m.tac);
  w.pac = values(m.pac);
  w.electrodes = values(m.electrodes);
  return w;
}

}  // namespace graspflow::tactile
