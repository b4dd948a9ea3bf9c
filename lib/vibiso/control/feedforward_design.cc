#include "vibiso/control/feedforward_design.h"

#include <algorithm>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr const char* kMethodNames[] = {"melms", "sincos", "basis", "fdcb", "adjoint", "lqff"};
constexpr int kMethodCount = 6;

}  // namespace

std::string ToString(FeedforwardMethod method) { return kMethodNames[static_cast<int>(method)]; }

FeedforwardMethod FeedforwardMethodFromString(const std::string& name, const std::string& what) {
  for (int i = 0; i < kMethodCount; ++i) {
    if (name == kMethodNames[i]) return static_cast<FeedforwardMethod>(i);
  }
  throw UsageError(what + ": expected melms, sincos, basis, fdcb, adjoint or lqff, got '" + name +
                   "'");
}

std::unique_ptr<FeedforwardController> MakeController(const FeedforwardDesign& d) {
  switch (d.method) {
    case FeedforwardMethod::kMeLms: {
      const Eigen::Index r =
          std::max<Eigen::Index>(1, static_cast<Eigen::Index>(d.reference_names.size()));
      auto c = std::make_unique<MultipleErrorLms>(*d.plant_fir, r, d.lms, d.mu);
      if (d.bound) c->SetStepBound(*d.bound);
      return c;
    }
    case FeedforwardMethod::kSineCosine:
      return std::make_unique<ClearBoxSineCosine>(*d.disturbance_free, d.fs, d.sincos);
    case FeedforwardMethod::kAdaptiveBasis:
      return std::make_unique<ClearBoxAdaptiveBasis>(*d.disturbance_free, d.fs, d.basis);
    case FeedforwardMethod::kFrequencyDomainClearBox:
      return std::make_unique<FrequencyDomainClearBox>(d.plant_response, d.fs, d.fdcb);
    case FeedforwardMethod::kAdjoint:
      return std::make_unique<AdjointRepetitiveController>(*d.plant_fir, d.fs, d.adjoint);
    case FeedforwardMethod::kLqff:
      return std::make_unique<LqffController>(d.lqff->controller);
  }
  throw UsageError("unknown feedforward method");
}

}  // namespace vibiso
