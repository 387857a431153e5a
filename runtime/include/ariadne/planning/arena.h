// The one way runtime classes take their memory at Init(): the caller's arena,
// or else one block allocated here, carved into 64-byte aligned parts.
// For the runtime, the planners and the simulator built with it, not for
// robots (their surface is the headers directly in ariadne/).
#ifndef ARIADNE_PLANNING_ARENA_H_
#define ARIADNE_PLANNING_ARENA_H_

#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <span>

#include "ariadne/status.h"

namespace ariadne::planning {

inline constexpr size_t kArenaAlign = 64;

inline size_t AlignUp(size_t n) { return (n + kArenaAlign - 1) / kArenaAlign * kArenaAlign; }

// Hands out aligned parts of one block in order. With a null base it only
// counts, so the same carving code can size an arena.
class ArenaCursor {
 public:
  ArenaCursor() = default;
  explicit ArenaCursor(std::byte* base) : base_(base) {}

  std::byte* Take(size_t bytes) {
    std::byte* p = base_ ? base_ + used_ : nullptr;
    used_ += AlignUp(bytes);
    return p;
  }
  template <typename T>
  T* Take(size_t count) {
    return reinterpret_cast<T*>(Take(count * sizeof(T)));
  }
  size_t used() const { return used_; }
  // The first aligned byte: where the first part was (or will be) carved.
  std::byte* base() const { return base_; }

 private:
  std::byte* base_ = nullptr;
  size_t used_ = 0;
};

// Bytes to ask for when the parts need `carved` bytes: room to align any base.
inline size_t ArenaBytesFor(size_t carved) { return carved + kArenaAlign; }

// Uses `arena`, or allocates `need` bytes into `owned` when it is empty, and
// points `cursor` at its first aligned byte. `too_small` is the message for a
// caller's arena below `need`.
inline Status AcquireArena(size_t need, std::span<std::byte> arena,
                           std::unique_ptr<std::byte[]>* owned, const char* too_small,
                           ArenaCursor* cursor) {
  if (arena.empty()) {
    owned->reset(new (std::nothrow) std::byte[need]);
    ARIADNE_ENSURE(*owned != nullptr, kCapacityExceeded, "could not allocate the arena");
    arena = {owned->get(), need};
  }
  if (arena.size() < need) return Status(StatusCode::kCapacityExceeded, too_small);
  const auto base = reinterpret_cast<uintptr_t>(arena.data());
  *cursor = ArenaCursor(arena.data() + (AlignUp(base) - base));
  return Status::Ok();
}

}  // namespace ariadne::planning

#endif  // ARIADNE_PLANNING_ARENA_H_
