# The d-mesh: enveloped set, kept tets, marked vertices, inadequate-edge passes.
tetpress_stage(dmesh SOURCES placeholder.cpp DEPS tetpress_core TBB::tbb)
