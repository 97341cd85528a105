// Test-only loaders for the shared models (OBJ v/f lines; patch complex = multi.json + OFF
// files, bit-identical vertices merged), so these tests do not depend on the io stage.
#pragma once

#include <string>

#include "tetpress/boundary_model.hpp"

namespace tetpress::test {

BoundaryModel load_obj(const std::string& path);            // one region: [1, 0]
BoundaryModel load_patch_complex(const std::string& dir);   // dir/multi.json + patch files

}  // namespace tetpress::test
