// A feedforward design as portable C99: `vibiso export controller --format c`. One header and one
// source (PREFIX.h, PREFIX.c) that need math.h and nothing else of libc (no stdio, malloc or
// complex.h), keep all state in one fixed-size struct and reproduce the library controller's
// per-sample order (control/controller.h):
//
//   PREFIX_state s;  PREFIX_init(&s);
//   each sample k:   PREFIX_command(&s, x(k), u(k));          // from data up to k - 1 and x(k)
//                    ... apply u(k) (limits), measure y(k) ...
//                    PREFIX_observe(&s, y(k), u_applied(k));   // adapt on y(k)
//
// Supported: sincos (fixed frequencies: track = false; the tracker's Ceres tone fit has no exact
// C counterpart), basis, melms (with or without the error weighting's band-pass), fdcb
// (allocation none), adjoint (the causal form) and lqff. Anything else, or an option the generator
// does not implement, is a UsageError naming it: the generated code never differs silently from the
// library.
//
// Cost figures: multiply-adds (a multiplication, usually fused with an addition, counted once;
// additions alone are not counted), divisions, square roots, cos/sin and pow calls, per sample on
// the per-sample path and, for fdcb, per repetition at the repetition's end; the state and constant
// memory in bytes (sizeof of the struct's members and of the static const arrays, without
// padding).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "vibiso/control/feedforward_design.h"

namespace vibiso {

enum class CPrecision { kDouble, kFloat };
std::string ToString(CPrecision precision);  // "double", "float"
CPrecision CPrecisionFromString(const std::string& name, const std::string& what);

// The operation counts of one path (per sample, or per repetition update).
struct OperationCount {
  long long multiply_adds = 0;
  long long divisions = 0;
  long long square_roots = 0;
  long long trig = 0;    // cos or sin calls
  long long powers = 0;  // pow calls (lqff's backward differences)
  nlohmann::json ToJson() const;
};

struct ControllerCost {
  OperationCount per_sample;         // the steady state, adaptation on
  OperationCount per_repetition;     // fdcb: extra at each repetition's end; else zero
  long long repetition_samples = 0;  // fdcb: settle + batch; else 0
  long long state_bytes = 0;         // sizeof the state's members
  long long constant_bytes = 0;      // the static const arrays
  std::string note;                  // what the counts include, one line
  nlohmann::json ToJson() const;
};

struct CExportOptions {
  std::string name = "vibiso_ctrl";  // PREFIX: a C identifier (IsCIdentifier)
  CPrecision precision = CPrecision::kDouble;
  std::string header_name = "vibiso_ctrl.h";  // what PREFIX.c includes
};

struct GeneratedC {
  std::string header;  // PREFIX.h
  std::string source;  // PREFIX.c, includes "PREFIX.h"
  ControllerCost cost;
};

// True for [A-Za-z_][A-Za-z0-9_]* of at most 48 characters that is not a C keyword.
bool IsCIdentifier(const std::string& name);

// The generated code. Throws UsageError (one line naming the method or the option) for what is
// not supported, and as MakeController for an invalid design.
GeneratedC GenerateControllerC(const FeedforwardDesign& design, const CExportOptions& options);

}  // namespace vibiso
