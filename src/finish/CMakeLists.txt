# Finishing stage: quality-driven vertex relocation and placement of halted vertices.
tetpress_stage(finish SOURCES finish.cpp DEPS tetpress_core TBB::tbb fmt::fmt)
