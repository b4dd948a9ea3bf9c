// Helpers shared by the report tests and the report stage's: figure axes, counting what a
// generated text holds, and whether gnuplot is installed here.
#pragma once

#include <cstddef>
#include <string>

#include "vibiso/core/error.h"
#include "vibiso/report/figure.h"
#include "vibiso/report/gnuplot.h"

namespace vibiso::testing {

inline FigureAxis Ax(const std::string& label, const std::string& unit, bool log = false) {
  FigureAxis a;
  a.label = label;
  a.unit = unit;
  a.log = log;
  return a;
}

// How many times `what` occurs in `text` (overlapping occurrences too).
inline int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Tests that run the real gnuplot skip where FindGnuplot finds none.
inline bool HaveGnuplot() {
  try {
    FindGnuplot({});
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace vibiso::testing
