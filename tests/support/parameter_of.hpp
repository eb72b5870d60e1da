#pragma once

/// @file
/// The parameter a failing call names, for the bad-input tests of every module.

#include <string>

#include "odilab/core/error.hpp"

namespace odilab::test {

/// The parameter named by the core::InvalidInput that `f()` throws, or "none".
template <typename F>
std::string parameter_of(F&& f) {
  try {
    f();
  } catch (const core::InvalidInput& e) {
    return e.parameter();
  }
  return "none";
}

}  // namespace odilab::test
