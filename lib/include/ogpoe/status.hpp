// Status values returned by lib/: errors are values, never exceptions.
#pragma once

namespace ogpoe {

/// Outcome of a library call. `Ok` is the only success value.
enum class Status {
  Ok,
  NonFiniteInput,    ///< a NaN or Inf in the caller's data; nothing was changed
  CholeskyFailed,    ///< a covariance was not positive definite even after jitter escalation
  OptimizerFailed,   ///< the hyperparameter fit did not produce a usable point
  CapacityExceeded,  ///< more items than the compile-time capacity
  InvalidArgument,   ///< a size or option outside its documented range
  NotInitialized,    ///< the object has no posterior yet
  BufferTooSmall,    ///< serialisation target smaller than required
  CorruptData,       ///< a serialised buffer failed its version or checksum check
};

/// A short, stable, human-readable name (for logs and command-line tools).
constexpr const char* to_string(Status s) noexcept {
  switch (s) {
    case Status::Ok:
      return "ok";
    case Status::NonFiniteInput:
      return "non-finite input";
    case Status::CholeskyFailed:
      return "cholesky failed";
    case Status::OptimizerFailed:
      return "optimizer failed";
    case Status::CapacityExceeded:
      return "capacity exceeded";
    case Status::InvalidArgument:
      return "invalid argument";
    case Status::NotInitialized:
      return "not initialized";
    case Status::BufferTooSmall:
      return "buffer too small";
    case Status::CorruptData:
      return "corrupt data";
  }
  return "unknown";
}

}  // namespace ogpoe
