#pragma once
// Bad input as the verbs report it: exceptions of the named types become std::invalid_argument, which run_cli
// prints as one "error: …" line with status 2; any other exception stays an internal fault (status 1).
#include <stdexcept>
#include <utility>

namespace sppnet::apps {

namespace detail {
template <typename F, typename First, typename... Rest>
void call_reporting(F& f) {
  try {
    if constexpr (sizeof...(Rest) == 0) {
      f();
    } else {
      call_reporting<F, Rest...>(f);
    }
  } catch (const First& e) {
    throw std::invalid_argument(e.what());
  }
}
}  // namespace detail

// A verb callback that runs `f`, with exceptions of the types Bad… (their messages name the file) as bad input.
template <typename... Bad, typename F>
auto as_bad_input(F f) {
  return [f = std::move(f)]() mutable { detail::call_reporting<F, Bad...>(f); };
}

}  // namespace sppnet::apps
