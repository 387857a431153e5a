// Status values returned by every fallible runtime call.
//
// The runtime never throws and never aborts on bad input: a call that cannot do
// its job returns a Status whose code says what kind of failure it is and whose
// message (a string literal with static lifetime) says what exactly was wrong.
#ifndef ARIADNE_STATUS_H_
#define ARIADNE_STATUS_H_

namespace ariadne {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,     // A value the caller passed is out of its documented range.
  kCapacityExceeded,    // A fixed capacity chosen at Init() is too small for this input.
  kFailedPrecondition,  // The call is not valid in the object's current state.
  kOutOfRange,          // A position or index lies outside the map or the graph.
  kDataLoss,            // A file or buffer is malformed or corrupt.
};

class [[nodiscard]] Status {
 public:
  constexpr Status() = default;
  constexpr Status(StatusCode code, const char* message) : code_(code), message_(message) {}

  static constexpr Status Ok() { return Status(); }

  constexpr bool ok() const { return code_ == StatusCode::kOk; }
  constexpr StatusCode code() const { return code_; }
  // Never null; "ok" for a successful status.
  constexpr const char* message() const { return message_; }

 private:
  StatusCode code_ = StatusCode::kOk;
  const char* message_ = "ok";
};

const char* StatusCodeName(StatusCode code);

}  // namespace ariadne

// Returns `expr`'s status from the enclosing function unless it is ok.
#define ARIADNE_RETURN_IF_ERROR(expr)           \
  do {                                          \
    const ::ariadne::Status ariadne_s_ = (expr); \
    if (!ariadne_s_.ok()) return ariadne_s_;     \
  } while (0)

// Returns a status with `code` and the literal `message` unless `cond` holds.
#define ARIADNE_ENSURE(cond, code, message)                                   \
  do {                                                                        \
    if (!(cond)) return ::ariadne::Status(::ariadne::StatusCode::code, message); \
  } while (0)

#endif  // ARIADNE_STATUS_H_
