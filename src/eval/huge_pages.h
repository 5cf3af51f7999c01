#pragma once
// Large buffers (decoded texture planes, baked images) are written once, right after
// allocation. With 4 KiB pages that first touch costs a page fault per 4 KiB, a
// noticeable share of a bake; asking for transparent huge pages makes it one fault
// per 2 MiB (and fewer TLB misses when reading). Advisory only: the values are the
// same either way, and where the OS offers nothing this does nothing.
#include <cstddef>

namespace cl::eval {

// Advises huge pages for the whole 2 MiB pages inside [p, p + bytes). Call it before
// the buffer is first written. Small buffers are left alone.
void advise_huge_pages(void* p, size_t bytes);

}  // namespace cl::eval
