// Continuous to discrete conversion.
#pragma once

#include "vibiso/core/state_space.h"

namespace vibiso {

// Exact zero-order-hold discretisation with sample time dt > 0 s:
//   Ad = e^{A dt},  Bd = int_0^dt e^{A s} ds B,
// both from one matrix exponential of the block matrix [[A, B], [0, 0]] dt (Van Loan), which
// also handles singular A (integrators). C and D are unchanged; names/units are carried over.
// Throws UsageError if dt <= 0 or `continuous` is already discrete.
StateSpace DiscretizeZoh(const StateSpace& continuous, double dt);

}  // namespace vibiso
