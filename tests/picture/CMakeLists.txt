# Tests of the picture writer: PNG/SVG written and read back (size, region and colour-map
# colours in the cut view), the default cut axis, bad options and atomic failures.
tetpress_test(picture SOURCES test_picture.cpp DEPS tetpress_picture)
