#include "tactile/biotac_csv.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

namespace graspflow::tactile {

namespace fs = std::filesystem;

TactileWindow TactileWindow::slice(int begin, int end) const {
  begin = std::clamp(begin, 0, rows());
  end = std::clamp(end, begin, rows());
  TactileWindow w;
  w.source = source;
  w.material = material;
  w.trial = trial;
  w.row_hz = row_hz;
  w.start_s = start_s + begin / row_hz;
  const auto cut = [&](const std::vector<float>& v, size_t per_row) {
    return std::vector<float>(v.begin() + static_cast<long>(begin * per_row), v.begin() + static_cast<long>(end * per_row));
  };
  w.pdc = cut(pdc, 1);
  w.tdc = cut(tdc, 1);
  w.tac = cut(tac, 1);
  w.pac = cut(pac, kPacPerRow);
  w.electrodes = cut(electrodes, kElectrodes);
  return w;
}

namespace {

// Splits one CSV line on commas; a trailing comma (the data set ends every row with one) adds
// no field.
std::vector<std::string_view> fields_of(std::string_view line) {
  std::vector<std::string_view> out;
  size_t start = 0;
  while (start <= line.size()) {
    const size_t comma = line.find(',', start);
    const size_t end = comma == std::string_view::npos ? line.size() : comma;
    out.push_back(line.substr(start, end - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (!out.empty() && out.back().empty()) out.pop_back();
  return out;
}

bool parse_number(std::string_view text, double& out) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\r' || text.back() == '\t')) text.remove_suffix(1);
  if (text.empty()) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && end == text.data() + text.size() && std::isfinite(out);
}

}  // namespace

Result<TactileWindow> read_biotac_csv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::error(path + ": cannot open the recording");
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();

  TactileWindow w;
  w.source = path;
  static const std::regex named(R"(mat(\d+)_(\d+)_bio\.csv$)");
  std::smatch m;
  const std::string name = fs::path(path).filename().string();
  if (std::regex_search(name, m, named)) {
    w.material = std::stoi(m[1]);
    w.trial = std::stoi(m[2]);
  }

  // Column of each value in the header, so that the reader does not depend on their order.
  enum { kTime, kTdc, kTac, kPdc, kFirstPac, kFirstElectrode = kFirstPac + kPacPerRow, kColumns = kFirstElectrode + kElectrodes };
  std::array<int, kColumns> column;
  column.fill(-1);
  size_t pos = 0;
  int line_no = 0;
  size_t width = 0;
  double last_time = -1e300;
  while (pos < text.size()) {
    size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    const std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = fields_of(line);
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    if (line_no == 1) {
      std::vector<std::string> names;
      for (auto f : fields) {
        std::string s(f);
        std::erase_if(s, [](char c) { return c == ' ' || c == '\r' || c == '"'; });
        names.push_back(s);
      }
      const auto find = [&](const std::string& want, int slot) -> Status {
        const auto it = std::find(names.begin(), names.end(), want);
        if (it == names.end()) return Status::error(where + "the header has no '" + want + "' column");
        column[slot] = static_cast<int>(it - names.begin());
        return Status::ok();
      };
      for (auto [n, slot] : {std::pair{"timestamp", kTime}, {"tdc", kTdc}, {"tac", kTac}, {"pdc", kPdc}})
        if (Status s = find(n, slot); !s.is_ok()) return s;
      for (int i = 0; i < kPacPerRow; ++i)
        if (Status s = find("pac" + std::to_string(i + 1), kFirstPac + i); !s.is_ok()) return s;
      for (int i = 0; i < kElectrodes; ++i)
        if (Status s = find("ele" + std::to_string(i + 1), kFirstElectrode + i); !s.is_ok()) return s;
      width = names.size();
      continue;
    }
    if (fields.size() < width)
      return Status::error(where + std::to_string(fields.size()) + " values, the header names " + std::to_string(width) +
                           " (a row cut short?)");
    std::array<double, kColumns> v;
    for (int c = 0; c < kColumns; ++c)
      if (!parse_number(fields[column[c]], v[c]))
        return Status::error(where + "value " + std::to_string(column[c] + 1) + " ('" + std::string(fields[column[c]]) +
                             "') is not a finite number");
    if (v[kTime] < last_time)
      return Status::error(where + "the timestamp goes backwards");
    last_time = v[kTime];
    w.tdc.push_back(static_cast<float>(v[kTdc]));
    w.tac.push_back(static_cast<float>(v[kTac]));
    w.pdc.push_back(static_cast<float>(v[kPdc]));
    for (int i = 0; i < kPacPerRow; ++i) w.pac.push_back(static_cast<float>(v[kFirstPac + i]));
    for (int i = 0; i < kElectrodes; ++i) w.electrodes.push_back(static_cast<float>(v[kFirstElectrode + i]));
  }
  if (line_no == 0) return Status::error(path + ": is empty");
  if (w.rows() == 0) return Status::error(path + ": has a header but no readings");
  return w;
}

Result<std::vector<RecordingFile>> list_biotac_recordings(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::error(dir + ": no such folder");
  static const std::regex named(R"(^mat(\d+)_(\d+)_bio\.csv$)");
  std::vector<RecordingFile> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    const std::string name = entry.path().filename().string();
    std::smatch m;
    if (!std::regex_search(name, m, named)) continue;
    found.push_back({entry.path().string(), std::stoi(m[1]), std::stoi(m[2])});
  }
  std::sort(found.begin(), found.end(), [](const RecordingFile& a, const RecordingFile& b) {
    return std::tie(a.material, a.trial) < std::tie(b.material, b.trial);
  });
  if (found.empty()) return Status::error(dir + ": holds no BioTac recordings (matM/matM_N_bio.csv)");
  return found;
}

std::string biotac_material_name(int material) {
  static const char* names[] = {"carpet net", "cotton", "bath towel", "fake leather", "polypropylene mixed",
                                "felt", "soft material 2", "paper 2", "polypropylene smooth", "polypropylene thin",
                                "soft material 1", "cork", "EVA foam", "paper 1", "fibre board",
                                "hard wood", "styrofoam", "soft sponge", "polyethylene foam", "steel"};
  if (material >= 1 && material <= 20) return names[material - 1];
  return "material " + std::to_string(material);
}

bool biotac_is_textile(int material) {
  return material == 1 || material == 2 || material == 3 || material == 6 || material == 11;
}

}  // namespace graspflow::tactile
