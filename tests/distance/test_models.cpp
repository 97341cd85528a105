// Test-only loaders for the shared models: short, trusting well-formed input, throwing
// std::runtime_error on anything unexpected.
#include "distance/test_models.hpp"

#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include <nlohmann/json.hpp>

#include "support/obj_file.hpp"

namespace tetpress::test {

BoundaryModel load_obj(const std::string& path) {
  const testing::ObjFile obj = testing::read_obj_file(path);
  BoundaryModel m;
  m.source = path;
  for (const auto& p : obj.points) m.vertices.push_back({p[0], p[1], p[2]});
  m.triangles = obj.triangles;
  m.triangle_regions.assign(m.triangles.size(), {1, 0});
  return m;
}

BoundaryModel load_patch_complex(const std::string& dir) {
  std::ifstream js(dir + "/multi.json");
  if (!js) throw std::runtime_error("cannot open " + dir + "/multi.json");
  const nlohmann::json manifest = nlohmann::json::parse(js);
  BoundaryModel m;
  m.source = dir;
  std::map<std::tuple<double, double, double>, int32_t> index;
  for (const auto& patch : manifest.at("patches")) {
    const std::string file = dir + "/" + patch.at("file").get<std::string>();
    const RegionPair rp{patch.at("regions")[0].get<int32_t>(), patch.at("regions")[1].get<int32_t>()};
    std::ifstream in(file);
    if (!in) throw std::runtime_error("cannot open " + file);
    std::string text;
    std::string line;
    while (std::getline(in, line)) {
      if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
      text += line + "\n";
    }
    std::istringstream s(text);
    std::string magic;
    std::size_t nv = 0, nf = 0, ne = 0;
    s >> magic >> nv >> nf >> ne;
    if (magic != "OFF") throw std::runtime_error(file + ": not OFF");
    std::vector<int32_t> local(nv);
    for (std::size_t i = 0; i < nv; ++i) {
      Vec3 v;
      s >> v.x >> v.y >> v.z;
      const auto [it, fresh] =
          index.emplace(std::tuple{v.x, v.y, v.z}, static_cast<int32_t>(m.vertices.size()));
      if (fresh) m.vertices.push_back(v);
      local[i] = it->second;
    }
    m.patches.push_back({patch.at("file").get<std::string>(), rp});
    for (std::size_t f = 0; f < nf; ++f) {
      int n = 0, a = 0, b = 0, c = 0;
      s >> n >> a >> b >> c;
      if (!s || n != 3) throw std::runtime_error(file + ": bad face");
      m.triangles.push_back({local[a], local[b], local[c]});
      m.triangle_regions.push_back(rp);
      m.triangle_patch.push_back(static_cast<int32_t>(m.patches.size() - 1));
    }
  }
  return m;
}

}  // namespace tetpress::test
