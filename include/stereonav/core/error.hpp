#pragma once
// One mechanism per kind of failure (STYLE.md):
//  - bad input from outside (files, flags, configs, sensors) -> stereonav::Error, caught at the app edge
//    and printed as one line;
//  - a broken internal invariant -> STEREONAV_CHECK, always on (also in Release), throws InternalError;
//  - algorithm outcomes (no feasible arc, ...) are status values, never exceptions.
#include <stdexcept>
#include <string>

namespace stereonav {

/// Bad input: the message names the thing, the value and the fix, on one line. Control characters in
/// it (a newline inside a quoted value, say) are written as \n, \r, \t or \xNN, so it stays one line.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message);
  explicit Error(const char* message) : Error(std::string(message)) {}
};

/// A programming error: an invariant the code itself must keep.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void failCheck(const char* condition, const char* file, int line, const std::string& what);
}  // namespace detail

}  // namespace stereonav

/// Always-on invariant check (unlike assert, it does not vanish in Release builds).
#define STEREONAV_CHECK(cond, what)                                              \
  do {                                                                           \
    if (!(cond)) ::stereonav::detail::failCheck(#cond, __FILE__, __LINE__, what); \
  } while (false)
