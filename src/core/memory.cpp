#include "stereonav/core/memory.hpp"

#include <cstdlib>  // defines __GLIBC__ where it is glibc
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace stereonav {

void retainFreedMemory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // (setting it also stops glibc's own adjusting of both)
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
}

}  // namespace stereonav
