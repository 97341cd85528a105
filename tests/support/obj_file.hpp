// Test support: the `v x y z` and `f a b c ...` lines of an OBJ file (a/b/c forms, polygons
// fanned from their first corner), trusting well-formed input; nothing else is read.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace tetpress::testing {

struct ObjFile {
  std::vector<std::array<double, 3>> points;
  std::vector<std::array<int32_t, 3>> triangles;  // 0-based
};

inline ObjFile read_obj_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  ObjFile obj;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      std::array<double, 3> p{};
      ls >> p[0] >> p[1] >> p[2];
      obj.points.push_back(p);
    } else if (tag == "f") {
      std::vector<int32_t> idx;
      std::string word;
      while (ls >> word) idx.push_back(std::stoi(word.substr(0, word.find('/'))) - 1);
      for (std::size_t i = 2; i < idx.size(); ++i) obj.triangles.push_back({idx[0], idx[i - 1], idx[i]});
    }
  }
  return obj;
}

}  // namespace tetpress::testing
