#pragma once

// The analytic part's parallel loops. Normally TBB's; under MMREL_STD_THREADS (the tsan preset) plain
// std::threads over an atomic index, because Debian's libtbb is not instrumented: ThreadSanitizer cannot
// see TBB's hand-overs and reports each as a race. Either way every index runs exactly once and the
// callers combine the results in index order, so the numbers are the same.

#include <cstddef>
#include <exception>
#include <utility>

#ifdef MMREL_STD_THREADS
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>
#else
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#endif

namespace mmrel::detail {

#ifdef MMREL_STD_THREADS
// body(i) for i in [0, count) on up to hardware_concurrency threads; the first error by index is rethrown.
template <class Index, class Body>
void parallelFor(Index count, const Body& body) {
  if (count <= Index{0}) return;
  const auto n = static_cast<std::size_t>(count);
  const std::size_t workers = std::min<std::size_t>(n, std::max(1u, std::thread::hardware_concurrency()));
  std::atomic<std::size_t> claimed{0};
  std::vector<std::exception_ptr> errors(n);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < workers; ++t)
    threads.emplace_back([&] {
      for (std::size_t i; (i = claimed.fetch_add(1)) < n;) {
        try {
          body(static_cast<Index>(i));
        } catch (...) {
          errors[i] = std::current_exception();
        }
      }
    });
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
}

template <class... Tasks>
void parallelInvoke(const Tasks&... tasks) {
  std::vector<std::exception_ptr> errors(sizeof...(Tasks));
  std::vector<std::thread> threads;
  std::size_t slot = 0;
  auto start = [&](const auto& task) {
    threads.emplace_back([&task, &error = errors[slot++]] {
      try {
        task();
      } catch (...) {
        error = std::current_exception();
      }
    });
  };
  (start(tasks), ...);
  for (std::thread& thread : threads) thread.join();
  for (const std::exception_ptr& error : errors)
    if (error) std::rethrow_exception(error);
}
#else
template <class Index, class Body>
void parallelFor(Index count, const Body& body) {
  tbb::parallel_for(Index{0}, count, body);
}

template <class... Tasks>
void parallelInvoke(const Tasks&... tasks) {
  tbb::parallel_invoke(tasks...);
}
#endif

// body(i) for i in [0, count) in chunks of `chunk` indices, each chunk in parallel, and
// after_chunk(done) on the calling thread after each: progress reported from the thread that called.
template <class Index, class Body, class AfterChunk>
void parallelForInChunks(Index count, Index chunk, const Body& body, const AfterChunk& after_chunk) {
  for (Index first = 0; first < count; first += chunk) {
    const Index n = count - first < chunk ? count - first : chunk;
    parallelFor(n, [&](Index i) { body(first + i); });
    after_chunk(n);
  }
}

}  // namespace mmrel::detail
