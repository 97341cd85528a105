# The d-mesh: enveloped set, kept tets, marked vertices, inadequate-edge passes.
tetpress_stage(dmesh SOURCES build_dmesh.cpp evaluate.cpp bisect.cpp refinement_edges.cpp landing.cpp settle.cpp region_marks.cpp label_regions.cpp DEPS tetpress_core TBB::tbb)
