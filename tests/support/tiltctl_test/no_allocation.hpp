#pragma once

// Proves that a block of code allocates nothing: Eigen's own check (EIGEN_RUNTIME_NO_MALLOC,
// which asserts inside Eigen's allocator) plus a global operator-new counter for everything
// else. Only the runtime test executable defines the counter (tests/runtime/alloc_counter.cpp).

#include <cstddef>

#include <Eigen/Core>

namespace tiltctl_test {

/// Number of calls to the global operator new / new[] so far (all threads).
std::size_t allocation_count() noexcept;

/// Counts allocations while alive; with EIGEN_RUNTIME_NO_MALLOC also makes Eigen assert on any.
class NoAllocationScope {
 public:
  NoAllocationScope() noexcept : start_(allocation_count()) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
    Eigen::internal::set_is_malloc_allowed(false);
#endif
  }
  ~NoAllocationScope() { release(); }
  NoAllocationScope(const NoAllocationScope&) = delete;
  NoAllocationScope& operator=(const NoAllocationScope&) = delete;

  /// Ends the scope (re-enables Eigen's allocator) and returns the allocations made inside.
  std::size_t release() noexcept {
    if (!released_) {
#ifdef EIGEN_RUNTIME_NO_MALLOC
      Eigen::internal::set_is_malloc_allowed(true);
#endif
      count_ = allocation_count() - start_;
      released_ = true;
    }
    return count_;
  }

 private:
  std::size_t start_;
  std::size_t count_ = 0;
  bool released_ = false;
};

}  // namespace tiltctl_test
