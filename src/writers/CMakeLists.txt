# Tet-mesh writers (MSH 4.1/2.2, Medit, VTU, TetGen) and per-tet quality measures.
tetpress_stage(writers
  SOURCES
    boundary_faces.cpp
    mesh_checks.cpp
    output_file.cpp
    quality.cpp
    write_medit_vtu.cpp
    write_msh.cpp
    write_tet_mesh.cpp
  DEPS tetpress_core TBB::tbb fmt::fmt)
