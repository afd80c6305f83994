#include "tracker/genki_files.hpp"

#include <fstream>
#include <iterator>
#include <sstream>

namespace toonface::tracker {

Result<std::set<std::string>> read_genki_carryovers(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open the carry-over list"};
  std::set<std::string> dropped;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name;
    fields >> name;
    dropped.insert(name);
  }
  return dropped;
}

Result<std::vector<GenkiLabel>> read_genki_labels(const std::string& path) {
  std::ifstream in(path);
  if (!in) return Error{path + ": cannot open GENKI labels"};
  std::vector<GenkiLabel> labels;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    GenkiLabel label;
    if (!(fields >> label.smile >> label.yaw_rad >> label.pitch_rad >> label.roll_rad) ||
        (label.smile != 0 && label.smile != 1)) {
      return Error{path + ": line " + std::to_string(labels.size() + 1) +
                   " is not `smile yaw pitch roll` with a 0/1 smile"};
    }
    labels.push_back(label);
  }
  return labels;
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace toonface::tracker
