// Parsers for the option values the stages share, with one-line UsageErrors naming the option.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>

namespace vibiso {

// Two numbers around a colon; `form` says what is expected, e.g. "LO:HI in Hz" or "T0:T1 in
// seconds". A side may be empty only when allow_empty (it is then unset).
std::pair<std::optional<double>, std::optional<double>> ParseRange(const std::string& text,
                                                                   const std::string& option,
                                                                   const std::string& form,
                                                                   bool allow_empty);

// One value for every one of m channels or m comma-separated values, each finite and >= 0
// (> 0 when positive), in `unit`; "none" gives m zeros when allow_none.
Eigen::VectorXd ParsePerChannel(const std::string& text, Eigen::Index m, const std::string& option,
                                bool allow_none, bool positive);

}  // namespace vibiso
