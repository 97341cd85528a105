// The extension module tetpress._tetpress: meshes numpy arrays or model files with the job of
// the command line (MeshJob) and writes tet meshes; python/tetpress/__init__.py wraps it.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>
#include <tbb/global_control.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "tetpress/errors.hpp"
#include "tetpress/io.hpp"
#include "tetpress/mesh_job.hpp"
#include "tetpress/picture.hpp"
#include "tetpress/writers.hpp"

namespace py = pybind11;

namespace tetpress::python {
namespace {

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IntArray = py::array_t<int64_t, py::array::c_style | py::array::forcecast>;

// Rows of `columns` values: the (n, columns) shape, else ValueError naming `what`.
void require_rows(const py::array& array, py::ssize_t columns, const char* what) {
  if (array.ndim() != 2 || array.shape(1) != columns)
    throw InvalidInput(fmt::format("{}: expected an array of shape (n, {}), got {} dimensions{}", what, columns,
                                   array.ndim(), array.ndim() == 2 ? fmt::format(" of shape (n, {})", array.shape(1)) : ""));
}

int32_t checked_int32(int64_t value, const char* what) {
  if (value < INT32_MIN || value > INT32_MAX) throw InvalidInput(fmt::format("{}: {} does not fit in 32 bits", what, value));
  return static_cast<int32_t>(value);
}

// The boundary model of the arrays: one closed surface (regions None: as the CLI reads a
// surface file) or triangles with region pairs [a, b] (canonical form, as a .msh gives it).
BoundaryModel model_of_arrays(const DoubleArray& vertices, const IntArray& triangles, const std::optional<IntArray>& regions,
                              const std::map<int32_t, std::string>& names) {
  require_rows(vertices, 3, "vertices");
  require_rows(triangles, 3, "triangles");
  const auto v = vertices.unchecked<2>();
  const auto t = triangles.unchecked<2>();
  SurfaceMesh surface;
  for (py::ssize_t i = 0; i < v.shape(0); ++i) {
    const Vec3 p{v(i, 0), v(i, 1), v(i, 2)};
    if (!is_finite(p)) throw InvalidInput(fmt::format("vertices: row {} is not finite", i));
    surface.vertices.push_back(p);
  }
  for (py::ssize_t i = 0; i < t.shape(0); ++i) {
    Triangle triangle;
    for (py::ssize_t k = 0; k < 3; ++k) {
      const int64_t index = t(i, k);
      if (index < 0 || index >= v.shape(0))
        throw InvalidInput(fmt::format("triangles: row {} refers to vertex {} of {}", i, index, v.shape(0)));
      triangle[static_cast<std::size_t>(k)] = static_cast<int32_t>(index);
    }
    surface.triangles.push_back(triangle);
  }
  if (surface.triangles.empty()) throw InvalidInput("triangles: no triangle to mesh");
  if (!regions) {
    BoundaryModel model = combine_closed_surfaces({surface}, {names.contains(1) ? names.at(1) : std::string("surface")});
    model.source = "the arrays";
    return model;
  }
  require_rows(*regions, 2, "regions");
  if (regions->shape(0) != triangles.shape(0))
    throw InvalidInput(fmt::format("regions: {} rows for {} triangles", regions->shape(0), triangles.shape(0)));
  const auto r = regions->unchecked<2>();
  BoundaryModel model;
  model.vertices = std::move(surface.vertices);
  model.triangles = std::move(surface.triangles);
  std::map<std::pair<int32_t, int32_t>, int32_t> patch_of_pair;
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    const RegionPair pair{checked_int32(r(i, 0), "regions"), checked_int32(r(i, 1), "regions")};
    if (pair.from < 0 || pair.to < 0 || pair.from == pair.to)
      throw InvalidInput(fmt::format("regions: row {} is [{}, {}]; expected two different ids >= 0 (0 = exterior)", i,
                                     pair.from, pair.to));
    const auto [it, added] = patch_of_pair.try_emplace({pair.from, pair.to}, static_cast<int32_t>(model.patches.size()));
    if (added) model.patches.push_back({fmt::format("regions {}|{}", pair.from, pair.to), pair});
    model.triangle_regions.push_back(pair);
    model.triangle_patch.push_back(it->second);
    for (const int32_t id : {pair.from, pair.to})
      model.region_names[id] = names.contains(id) ? names.at(id) : (id == 0 ? "exterior" : fmt::format("region {}", id));
  }
  model.source = "the arrays";
  canonicalize_boundary_model(model);
  return model;
}

// The keyword options of tetpress.mesh / mesh_file, named as the CLI's long options.
MeshJobOptions job_options(const py::dict& options) {
  MeshJobOptions job;
  const auto lengths = [](const py::handle& value) {
    std::vector<std::string> out;
    const auto one = [](const py::handle& item) {
      if (py::isinstance<py::str>(item)) return item.cast<std::string>();
      if (py::isinstance<py::float_>(item) || py::isinstance<py::int_>(item)) return fmt::format("{:.17g}", item.cast<double>());
      throw InvalidInput(fmt::format("expected a length like 0.01 or \"1%\", got {}", py::str(item).cast<std::string>()));
    };
    if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
      for (const py::handle item : value) out.push_back(one(item));
    } else {
      out.push_back(one(value));
    }
    return out;
  };
  for (const auto& [key_handle, value] : options) {
    const std::string key = key_handle.cast<std::string>();
    if (value.is_none()) continue;
    if (key == "edge_length") {
      job.edge_lengths = lengths(value);
    } else if (key == "max_level") {
      if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
        for (const py::handle item : value) job.max_levels.push_back(item.cast<int>());
      } else {
        job.max_levels.push_back(value.cast<int>());
      }
    } else if (key == "min_level") {
      job.min_level = value.cast<int>();
    } else if (key == "tolerance") {
      job.tolerance = lengths(value).front();
    } else if (key == "region_edge") {
      // {"salt": "0.5%", 2: 0.01} or ["salt=0.5%", ...]
      if (py::isinstance<py::dict>(value)) {
        for (const auto& [region, length] : value.cast<py::dict>())
          job.region_edges.push_back(py::str(region).cast<std::string>() + "=" + lengths(length).front());
      } else {
        for (const py::handle item : value) job.region_edges.push_back(item.cast<std::string>());
      }
    } else if (key == "coarse_cell") {
      job.coarse_cell = value.cast<double>();
    } else if (key == "feature_levels") {
      job.feature_levels = value.cast<int>();
    } else if (key == "focus_levels") {
      job.focus_levels = value.cast<int>();
    } else if (key == "stop_after") {
      job.stop_after = value.cast<std::string>();
    } else if (key == "allow_open") {
      job.allow_open = value.cast<bool>();
    } else if (key == "allow_self_intersections") {
      job.allow_self_intersections = value.cast<bool>();
    } else if (key == "finish") {
      job.finish = value.cast<bool>();
    } else if (key == "polish") {
      job.polish = value.cast<bool>();
    } else if (key == "measure_fidelity") {
      job.measure_fidelity = value.cast<bool>();
    } else {
      throw py::type_error(fmt::format("tetpress.mesh: unknown option '{}'", key));
    }
  }
  return job;
}

// One level as a dict: points, tets, regions, region_names, cell_data, report (JSON text).
py::dict level_dict(const MeshJob& job, const MeshJobLevel& level) {
  const TetMesh& mesh = level.result.mesh;
  py::array_t<double> points({static_cast<py::ssize_t>(mesh.vertices.size()), py::ssize_t{3}});
  auto p = points.mutable_unchecked<2>();
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k) p(static_cast<py::ssize_t>(i), k) = mesh.vertices[i][k];
  py::array_t<int64_t> tets({static_cast<py::ssize_t>(mesh.tets.size()), py::ssize_t{4}});
  auto t = tets.mutable_unchecked<2>();
  for (std::size_t i = 0; i < mesh.tets.size(); ++i)
    for (int k = 0; k < 4; ++k) t(static_cast<py::ssize_t>(i), k) = mesh.tets[i][static_cast<std::size_t>(k)];
  py::array_t<int32_t> regions(static_cast<py::ssize_t>(mesh.tet_region.size()));
  std::copy(mesh.tet_region.begin(), mesh.tet_region.end(), regions.mutable_data());
  py::dict cell_data;
  for (const auto& [name, values] : mesh.int_cell_data) {
    py::array_t<int32_t> array(static_cast<py::ssize_t>(values.size()));
    std::copy(values.begin(), values.end(), array.mutable_data());
    cell_data[py::str(name)] = array;
  }
  py::dict out;
  out["points"] = points;
  out["tets"] = tets;
  out["regions"] = regions;
  out["region_names"] = mesh.region_names;
  out["cell_data"] = cell_data;
  out["report"] = job.level_report(level, "", level.seconds).dump();
  return out;
}

py::list run_job(BoundaryModel model, const py::dict& options, std::optional<int> threads) {
  const MeshJobOptions job_opts = job_options(options);
  std::vector<MeshJobLevel> levels;
  std::optional<MeshJob> job;
  {
    const py::gil_scoped_release release;
    std::optional<tbb::global_control> limit;
    if (threads && *threads > 0)
      limit.emplace(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(*threads));
    job.emplace(std::move(model), job_opts);
    job->run({}, [&](MeshJobLevel& level) { levels.push_back(std::move(level)); });
  }
  py::list out;
  for (const MeshJobLevel& level : levels) out.append(level_dict(*job, level));
  return out;
}

using LabelArray = py::array_t<int32_t, py::array::c_style | py::array::forcecast>;

// The TetMesh of the arrays of a Python Mesh (checked: shapes, indices, one label per tet).
TetMesh mesh_of_arrays(const DoubleArray& points, const IntArray& tets, const LabelArray& regions,
                       const std::map<int32_t, std::string>& region_names,
                       const std::map<std::string, LabelArray>& cell_data) {
  require_rows(points, 3, "points");
  require_rows(tets, 4, "tets");
  TetMesh mesh;
  const auto p = points.unchecked<2>();
  for (py::ssize_t i = 0; i < p.shape(0); ++i) mesh.vertices.push_back({p(i, 0), p(i, 1), p(i, 2)});
  const auto t = tets.unchecked<2>();
  for (py::ssize_t i = 0; i < t.shape(0); ++i) {
    Tet tet;
    for (py::ssize_t k = 0; k < 4; ++k) {
      const int64_t index = t(i, k);
      if (index < 0 || index >= p.shape(0)) throw InvalidInput(fmt::format("tets: row {} refers to point {} of {}", i, index, p.shape(0)));
      tet[static_cast<std::size_t>(k)] = static_cast<int32_t>(index);
    }
    mesh.tets.push_back(tet);
  }
  if (regions.ndim() != 1 || regions.shape(0) != t.shape(0))
    throw InvalidInput(fmt::format("regions: expected one label per tet ({})", t.shape(0)));
  mesh.tet_region.assign(regions.data(), regions.data() + regions.shape(0));
  mesh.region_names = region_names;
  for (const auto& [name, values] : cell_data) {
    if (values.ndim() != 1 || values.shape(0) != t.shape(0))
      throw InvalidInput(fmt::format("cell data {}: expected one value per tet ({})", name, t.shape(0)));
    mesh.int_cell_data.emplace_back(name, std::vector<int32_t>(values.data(), values.data() + values.shape(0)));
  }
  return mesh;
}

void write_mesh(const std::filesystem::path& path, const DoubleArray& points, const IntArray& tets,
                const LabelArray& regions, const std::map<int32_t, std::string>& region_names,
                const std::map<std::string, LabelArray>& cell_data, const std::string& msh_version, bool binary) {
  const TetMesh mesh = mesh_of_arrays(points, tets, regions, region_names, cell_data);
  WriteOptions options;
  options.msh_version = msh_version;
  options.binary = binary;
  const py::gil_scoped_release release;
  write_tet_mesh(path, mesh, options);
}

}  // namespace
}  // namespace tetpress::python

PYBIND11_MODULE(_tetpress, module) {
  using namespace tetpress::python;
  module.doc() = "tetpress: tetrahedral meshes of single- and multi-region boundary models (the C++ core)";
  // Log lines on stderr as the CLI writes them; warnings and errors only unless asked.
  if (spdlog::get("tetpress") == nullptr) {
    auto logger = std::make_shared<spdlog::logger>("tetpress", std::make_shared<spdlog::sinks::stderr_sink_mt>());
    logger->set_pattern("tetpress: %l: %v");
    logger->set_level(spdlog::level::warn);
    spdlog::set_default_logger(logger);
  }
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const tetpress::InvalidInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const tetpress::IoError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const tetpress::MeshingFailed& e) {
      PyErr_SetString(PyExc_RuntimeError, (std::string("internal failure: ") + e.what()).c_str());
    }
  });
  module.def(
      "mesh_arrays",
      [](const DoubleArray& vertices, const IntArray& triangles, const std::optional<IntArray>& regions,
         const std::map<int32_t, std::string>& region_names, const py::dict& options, std::optional<int> threads) {
        return run_job(model_of_arrays(vertices, triangles, regions, region_names), options, threads);
      },
      py::arg("vertices"), py::arg("triangles"), py::arg("regions"), py::arg("region_names"), py::arg("options"),
      py::arg("threads"), "Meshes a boundary given as arrays; one dict per level.");
  module.def(
      "mesh_file",
      [](const std::vector<std::filesystem::path>& paths, const py::dict& options, std::optional<int> threads) {
        tetpress::BoundaryModel model;
        {
          const py::gil_scoped_release release;
          model = tetpress::read_boundary_model(paths);
        }
        return run_job(std::move(model), options, threads);
      },
      py::arg("paths"), py::arg("options"), py::arg("threads"), "Meshes the model in the files; one dict per level.");
  module.def("write_mesh", &write_mesh, py::arg("path"), py::arg("points"), py::arg("tets"), py::arg("regions"),
             py::arg("region_names"), py::arg("cell_data"), py::arg("msh_version") = "4.1", py::arg("binary") = false,
             "Writes a tet mesh, the format by the extension (.msh .mesh .vtu .node), as the CLI does.");
  module.def(
      "write_picture",
      [](const std::filesystem::path& path, const DoubleArray& points, const IntArray& tets, const LabelArray& regions,
         const std::map<int32_t, std::string>& region_names, int cut_axis, std::optional<double> cut_value,
         const std::string& title, double hausdorff_over_finest_edge, int width, int height) {
        const tetpress::TetMesh mesh = mesh_of_arrays(points, tets, regions, region_names, {});
        tetpress::PictureOptions options;
        options.cut_axis = cut_axis;
        options.cut_value = cut_value;
        options.title = title;
        options.hausdorff_over_finest_edge = hausdorff_over_finest_edge;
        options.width = width;
        options.height = height;
        const py::gil_scoped_release release;
        tetpress::write_picture(path, mesh, options);
      },
      py::arg("path"), py::arg("points"), py::arg("tets"), py::arg("regions"), py::arg("region_names"),
      py::arg("cut_axis"), py::arg("cut_value"), py::arg("title"), py::arg("hausdorff_over_finest_edge"),
      py::arg("width"), py::arg("height"), "Draws the picture of --picture (.png or .svg).");
  module.def(
      "set_log_level",
      [](const std::string& level) {
        const spdlog::level::level_enum parsed = spdlog::level::from_str(level);
        if (spdlog::level::to_string_view(parsed) != level && level != "warning")
          throw tetpress::InvalidInput(fmt::format("log level {}: expected debug, info, warning, error or off", level));
        spdlog::default_logger()->set_level(parsed);
      },
      py::arg("level"), "The level of the log lines on stderr: debug, info, warning (default), error, off.");
}
