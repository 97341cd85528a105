# Multi-region readers: MSH 4.1 (ASCII, binary), patch manifests, nested closed surfaces.
tetpress_test(io_model
  SOURCES test_msh.cpp test_shared_models.cpp test_manifest.cpp test_combine.cpp test_forms_agree.cpp test_canonical.cpp
  DEPS tetpress_io)
