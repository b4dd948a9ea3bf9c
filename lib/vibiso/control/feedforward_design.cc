#include "vibiso/control/feedforward_design.h"

#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <variant>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

constexpr const char* kMethodNames[] = {"melms", "sincos", "basis", "fdcb", "adjoint", "lqff"};
constexpr int kMethodCount = 6;

// FeedforwardDesign::method() is the variant's index.
template <FeedforwardMethod method, typename Design>
constexpr bool kAlternativeIs = std::is_same_v<
    std::variant_alternative_t<static_cast<std::size_t>(method), FeedforwardMethodDesign>, Design>;
static_assert(kAlternativeIs<FeedforwardMethod::kMeLms, MeLmsDesign>);
static_assert(kAlternativeIs<FeedforwardMethod::kSineCosine, SineCosineDesign>);
static_assert(kAlternativeIs<FeedforwardMethod::kAdaptiveBasis, AdaptiveBasisDesign>);
static_assert(
    kAlternativeIs<FeedforwardMethod::kFrequencyDomainClearBox, FrequencyDomainClearBoxDesign>);
static_assert(kAlternativeIs<FeedforwardMethod::kAdjoint, AdjointRcDesign>);
static_assert(kAlternativeIs<FeedforwardMethod::kLqff, LqffDesign>);
static_assert(std::variant_size_v<FeedforwardMethodDesign> == kMethodCount);

std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign&, const MeLmsDesign& m) {
  const Eigen::Index r =
      std::max<Eigen::Index>(1, static_cast<Eigen::Index>(m.reference_names.size()));
  auto c = std::make_unique<MultipleErrorLms>(m.plant_fir, r, m.options, m.mu);
  if (m.bound) c->SetStepBound(*m.bound);
  return c;
}
std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign& d,
                                                  const SineCosineDesign& m) {
  return std::make_unique<ClearBoxSineCosine>(m.disturbance_free, d.fs, m.options);
}
std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign& d,
                                                  const AdaptiveBasisDesign& m) {
  return std::make_unique<ClearBoxAdaptiveBasis>(m.disturbance_free, d.fs, m.options);
}
std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign& d,
                                                  const FrequencyDomainClearBoxDesign& m) {
  return std::make_unique<FrequencyDomainClearBox>(m.plant_response, d.fs, m.options);
}
std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign& d,
                                                  const AdjointRcDesign& m) {
  return std::make_unique<AdjointRepetitiveController>(m.plant_fir, d.fs, m.options);
}
std::unique_ptr<FeedforwardController> MakeMethod(const FeedforwardDesign&, const LqffDesign& m) {
  return std::make_unique<LqffController>(m.controller);
}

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
  return std::visit([&d](const auto& m) { return MakeMethod(d, m); }, d.method_design);
}

}  // namespace vibiso
