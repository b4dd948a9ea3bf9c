// Numbers in messages and summaries for people.
#pragma once

#include <string>

namespace vibiso {

// v with `significant` significant digits in the shortest of fixed or exponent form, as
// printf's %g (and std::ostream's default at that precision): 0.01, 1.5e-07, 2324.49.
std::string ShortNumber(double v, int significant = 6);

}  // namespace vibiso
