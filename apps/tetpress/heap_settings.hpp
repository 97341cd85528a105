// How the process's heap serves the meshing stages: large blocks come from the heap and stay
// there when freed, instead of a fresh mapping (and its page faults) per array.
#pragma once

namespace tetpress::app {

// glibc only (elsewhere nothing): blocks up to 256 MiB from the heap (not mmap), and up to
// 256 MiB free at its top kept. The stages allocate and free arrays of tens of MB in turn;
// with glibc's defaults each one is mapped, faulted in page by page and unmapped again.
// Measured on 2 cores, the binary before and after in turn, the same bytes: spot -e 0.5%
// 7.70 -> 7.04 s (max RSS 225 -> 228 MB), -l 19 29.1 -> 26.8 s (552 -> 588 MB), saltdome
// -l 13 14.1 -> 13.1 s (201 -> 209 MB), ogre -e 1% 15.0 -> 13.7 s; spot -l 13 (163K tets)
// 288 -> 294 bytes per tet.
void keep_large_blocks_on_the_heap();

}  // namespace tetpress::app
