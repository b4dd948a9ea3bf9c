// Numbers as text: in messages and summaries for people, and in the TOML vibiso writes.
#pragma once

#include <string>

namespace vibiso {

// v with `significant` significant digits in the shortest of fixed or exponent form, as
// printf's %g (and std::ostream's default at that precision): 0.01, 1.5e-07, 2324.49.
std::string ShortNumber(double v, int significant = 6);

// The shortest decimal text that reads back as the same double (std::to_chars): 0.1, 1e-07, 50.
std::string RoundTripNumber(double v);

// RoundTripNumber as a TOML float: a finite value that would read as an integer gets ".0"
// (50.0, 0.1, 1e-07); inf and nan stay as they are.
std::string FormatNumber(double v);

}  // namespace vibiso
