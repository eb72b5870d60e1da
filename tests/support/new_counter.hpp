#pragma once

/// @file
/// Counts the calls of the global operator new of a test or benchmark program: link
/// tests/support/new_counter.cpp into it (it replaces operator new and delete, so at most one
/// such file per program).

namespace odilab::test_support {

/// Calls of the global operator new since the program started.
long new_calls() noexcept;

}  // namespace odilab::test_support
