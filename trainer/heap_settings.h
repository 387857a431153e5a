// glibc's malloc serves blocks above 128 KiB with fresh mmap()s and returns
// them at free(), so every large temporary (Eigen's GEMM packing buffers, a
// grown batch) page-faults again on first touch; on these machines that cost
// more than the arithmetic (PyTorch ran 4x slower here for the same reason).
// KeepFreedMemory() raises the mmap threshold to its maximum (32 MiB) and
// stops trimming, so freed blocks are reused instead.
#ifndef ARIADNE_TRAINER_HEAP_SETTINGS_H_
#define ARIADNE_TRAINER_HEAP_SETTINGS_H_

#include <malloc.h>

namespace ariadne::trainer {

inline void KeepFreedMemory() {
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace ariadne::trainer

#endif  // ARIADNE_TRAINER_HEAP_SETTINGS_H_
