# Tet-mesh writers (MSH 4.1/2.2, Medit, VTU, TetGen) and per-tet quality measures.
tetpress_stage(writers SOURCES placeholder.cpp DEPS tetpress_core)
