#pragma once
/// \file
/// "Did you mean ...?" for names a user typed: commands, options, keys.
///
/// Thread safety: pure functions. Allocation: two rows of the distance table
/// per call; never on a hot path.

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>

namespace marq {

/// Optimal string alignment distance: insertions, deletions, substitutions
/// and swaps of two neighbouring characters each cost 1 ("gett" -> "get" is
/// 1, "hepl" -> "help" is 1).
std::size_t editDistance(std::string_view a, std::string_view b);

/// The candidate closest to `word`, if it is close enough to be a typo: at
/// most 2 edits, and fewer than half of the word's characters (so "x" does
/// not suggest "y"). Ties go to the first candidate.
std::optional<std::string> closestSpelling(std::string_view word,
                                           std::span<const std::string> candidates);

}  // namespace marq
