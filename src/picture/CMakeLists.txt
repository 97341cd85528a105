# The picture writer (PNG/SVG through cairo): cut view coloured by region or min dihedral,
# min-dihedral histogram per region and a title line; found with pkg-config.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)

tetpress_stage(picture
  SOURCES
    colours_and_text.cpp
    cut_axis.cpp
    cut_view.cpp
    picture.cpp
    quality_panel.cpp
  DEPS tetpress_core tetpress_writers PkgConfig::CAIRO TBB::tbb fmt::fmt)
