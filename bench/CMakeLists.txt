find_package(benchmark REQUIRED)
find_package(CGAL QUIET)
# Each benchmark lives in its own subfolder.
add_subdirectory(distance)
add_subdirectory(grid)
add_subdirectory(io)
