# The pipeline: the only place that includes several stages' headers.
tetpress_stage(pipeline SOURCES pipeline.cpp fidelity.cpp
  DEPS tetpress_distance tetpress_bmt tetpress_dmesh tetpress_compress tetpress_improve tetpress_writers TBB::tbb)
