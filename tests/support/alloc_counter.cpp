#include "alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define OGPOE_ALLOC_COUNTING 0
#else
#define OGPOE_ALLOC_COUNTING 1
#endif

namespace {
thread_local int armed_depth = 0;
thread_local std::uint64_t thread_count = 0;
inline void note() noexcept {
  if (armed_depth > 0) ++thread_count;
}
}  // namespace

namespace ogpoe::test {
bool alloc_counting_available() noexcept {
  return OGPOE_ALLOC_COUNTING != 0;
}
AllocationScope::AllocationScope() noexcept : start_(thread_count) {
  ++armed_depth;
}
AllocationScope::~AllocationScope() {
  --armed_depth;
}
std::uint64_t AllocationScope::count() const noexcept {
  return thread_count - start_;
}
std::uint64_t thread_alloc_count() noexcept {
  return thread_count;
}
}  // namespace ogpoe::test

#if OGPOE_ALLOC_COUNTING
// glibc's internal entry points: the interposed public symbols forward to them.
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void __libc_free(void*);

void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) {
  __libc_free(p);
}
int posix_memalign(void** out, std::size_t align, std::size_t n) {
  note();
  void* p = __libc_memalign(align, n);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
void* aligned_alloc(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
void* memalign(std::size_t align, std::size_t n) {
  note();
  return __libc_memalign(align, n);
}
}

// operator new is counted here and allocates through glibc directly, so each call counts once.
namespace {
void* counted_new(std::size_t n) {
  note();
  void* p = __libc_malloc(n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
void* counted_new_aligned(std::size_t n, std::size_t align) {
  note();
  void* p = __libc_memalign(align, n == 0 ? 1 : n);
  if (p == nullptr) std::abort();
  return p;
}
}  // namespace
void* operator new(std::size_t n) {
  return counted_new(n);
}
void* operator new[](std::size_t n) {
  return counted_new(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return counted_new(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return counted_new(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return counted_new_aligned(n, static_cast<std::size_t>(a));
}
void operator delete(void* p) noexcept {
  __libc_free(p);
}
void operator delete[](void* p) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  __libc_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  __libc_free(p);
}
#endif
