# tests of this stage: tetpress_test(...)
