// The one way runtime classes take their memory at Init(): the caller's arena,
// or else one block allocated here, carved into 64-byte aligned parts by an
// ArenaCursor, whose counting mode sizes it (ArenaBytesForParts() for a class
// whose parts are other classes' arenas).
// For the runtime, the planners and the simulator built with it, not for
// robots (their surface is the headers directly in ariadne/).
#ifndef ARIADNE_PLANNING_ARENA_H_
#define ARIADNE_PLANNING_ARENA_H_

#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <memory>
#include <new>
#include <span>

#include "ariadne/status.h"

namespace ariadne::planning {

inline constexpr size_t kArenaAlign = 64;

// In 64 bits, so that sizes computed for a 32-bit target can be checked.
inline constexpr uint64_t AlignUp(uint64_t n) {
  return (n + kArenaAlign - 1) / kArenaAlign * kArenaAlign;
}

// Hands out aligned parts of one block in order. With a null base it only
// counts, so the same carving code can size an arena. Sizes are 64-bit, so a
// count for a 32-bit target cannot wrap (ArenaBytesFor() refuses it).
class ArenaCursor {
 public:
  ArenaCursor() = default;
  explicit ArenaCursor(std::byte* base) : base_(base) {}

  std::byte* Take(uint64_t bytes) {
    std::byte* p = base_ ? base_ + used_ : nullptr;
    used_ += AlignUp(bytes);
    return p;
  }
  template <typename T>
  T* Take(uint64_t count) {
    return reinterpret_cast<T*>(Take(count * sizeof(T)));
  }
  uint64_t used() const { return used_; }
  // The first aligned byte: where the first part was (or will be) carved.
  std::byte* base() const { return base_; }

 private:
  std::byte* base_ = nullptr;
  uint64_t used_ = 0;
};

// Bytes to ask for when the parts need `carved` bytes: room to align any
// base; 0 when that does not fit a size_t.
inline size_t ArenaBytesFor(uint64_t carved) {
  return carved > SIZE_MAX - kArenaAlign ? 0 : size_t(carved + kArenaAlign);
}

// ArenaBytesFor() the aligned sum of `parts`, each computed in 64 bits; 0
// when a part is 0 (an invalid size) or above 2^56, or when the sum does not
// fit a size_t (a 32-bit target). Up to 2^7 parts cannot wrap the sum.
inline size_t ArenaBytesForParts(std::initializer_list<uint64_t> parts) {
  uint64_t carved = kArenaAlign;
  for (const uint64_t part : parts) {
    if (part == 0 || part > (uint64_t{1} << 56)) return 0;
    carved += AlignUp(part);
  }
  return carved > SIZE_MAX ? 0 : size_t(carved);
}

// An object constructed in an arena: PlacedBytes<T>() to carve, Place<T>()
// to construct it at the cursor's next part (a cursor with a base), and
// DestroyPlaced() to end its life before the arena goes.
template <typename T>
constexpr size_t PlacedBytes() {
  static_assert(alignof(T) <= kArenaAlign, "the arena aligns parts to 64 bytes");
  return AlignUp(sizeof(T));
}
template <typename T>
T* Place(ArenaCursor& cursor) {
  static_assert(alignof(T) <= kArenaAlign, "the arena aligns parts to 64 bytes");
  return new (cursor.Take(sizeof(T))) T{};
}
template <typename T>
void DestroyPlaced(T** object) {
  if (*object != nullptr) (*object)->~T();
  *object = nullptr;
}

// Uses `arena`, or allocates `need` bytes into `owned` when it is empty, and
// points `cursor` at its first aligned byte. `too_small` is the message for a
// caller's arena below `need`.
inline Status AcquireArena(size_t need, std::span<std::byte> arena,
                           std::unique_ptr<std::byte[]>* owned, const char* too_small,
                           ArenaCursor* cursor) {
  // A RequiredArenaBytes() of 0: sizes that are invalid or do not fit a size_t.
  ARIADNE_ENSURE(need > 0, kInvalidArgument, "the sizes give no arena that fits this target");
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
