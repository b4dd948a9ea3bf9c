#include "vibiso/plant/builtin.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <functional>
#include <set>
#include <string>

#include "vibiso/core/error.h"

namespace vibiso {
namespace {

ErrorKind KindOf(const std::function<void()>& f, std::string* message) {
  try {
    f();
  } catch (const Error& e) {
    *message = e.what();
    return e.kind();
  }
  ADD_FAILURE() << "no vibiso::Error thrown";
  return ErrorKind::kInput;
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(BuiltinPlants, ListsTheFiveDocumentedPlants) {
  std::set<std::string> names;
  for (const auto& info : ListBuiltinPlants()) {
    names.insert(info.name);
    EXPECT_FALSE(info.summary.empty()) << info.name;
  }
  EXPECT_EQ(names,
            (std::set<std::string>{"uqp", "naval-mount", "sdof", "two-mass", "random-mimo"}));
}

TEST(BuiltinPlants, EveryPlantIsConsistentAndStable) {
  for (const auto& info : ListBuiltinPlants()) {
    SCOPED_TRACE(info.name);
    const PlantModel m = MakeBuiltinPlant(info.name);
    EXPECT_EQ(m.name, info.name);
    EXPECT_NO_THROW(m.plant.Validate(info.name));
    EXPECT_TRUE(m.plant.continuous());
    EXPECT_EQ(m.plant.input_names.size(), static_cast<size_t>(m.plant.inputs()));
    EXPECT_EQ(m.plant.output_units.size(), static_cast<size_t>(m.plant.outputs()));
    EXPECT_EQ(m.Bw.rows(), m.plant.states());
    EXPECT_EQ(m.Dw.rows(), m.plant.outputs());
    EXPECT_EQ(m.Dw.cols(), m.Bw.cols());
    EXPECT_GE(m.Bw.cols(), 1);
    EXPECT_EQ(m.disturbance_names.size(), static_cast<size_t>(m.Bw.cols()));
    EXPECT_EQ(m.disturbance_units.size(), static_cast<size_t>(m.Bw.cols()));
    EXPECT_TRUE(m.Bw.allFinite());
    EXPECT_TRUE(m.Dw.allFinite());
    EXPECT_GT(m.default_fs, 0.0);
    EXPECT_GE(m.actuator_limit, 0.0);
    EXPECT_FALSE(m.parameters.empty());
    EXPECT_FALSE(m.description.empty());
    const Eigen::VectorXcd eig = m.plant.A.eigenvalues();
    EXPECT_LT(eig.real().maxCoeff(), 0.0);
  }
}

TEST(BuiltinPlants, UnknownPlantIsUsageErrorListingValidNames) {
  std::string msg;
  EXPECT_EQ(KindOf([] { MakeBuiltinPlant("uqpp"); }, &msg), ErrorKind::kUsage);
  EXPECT_TRUE(Contains(msg, "uqpp")) << msg;
  EXPECT_TRUE(Contains(msg, "naval-mount")) << msg;
  EXPECT_TRUE(Contains(msg, "random-mimo")) << msg;
}

TEST(BuiltinPlants, UnknownParameterIsUsageErrorListingValidParameters) {
  for (const auto& info : ListBuiltinPlants()) {
    SCOPED_TRACE(info.name);
    const PlantModel m = MakeBuiltinPlant(info.name);
    std::string msg;
    EXPECT_EQ(KindOf(
                  [&] {
                    MakeBuiltinPlant(info.name, {{"no_such_parameter", 1.0}});
                  },
                  &msg),
              ErrorKind::kUsage);
    EXPECT_TRUE(Contains(msg, "no_such_parameter")) << msg;
    EXPECT_TRUE(Contains(msg, m.parameters.begin()->first)) << msg;
  }
}

TEST(BuiltinPlants, NonPhysicalValueIsUsageErrorNamingTheParameter) {
  // Every plant has at least one strictly positive parameter; a negative value must be refused.
  for (const auto& info : ListBuiltinPlants()) {
    SCOPED_TRACE(info.name);
    const PlantModel m = MakeBuiltinPlant(info.name);
    int refused = 0;
    for (const auto& [name, value] : m.parameters) {
      std::string msg;
      try {
        MakeBuiltinPlant(info.name, {{name, -1.0 - std::abs(value)}});
        continue;  // a parameter that may be negative (e.g. a signed offset)
      } catch (const Error& e) {
        msg = e.what();
        EXPECT_EQ(e.kind(), ErrorKind::kUsage) << msg;
      }
      EXPECT_TRUE(Contains(msg, name)) << msg;
      ++refused;
    }
    EXPECT_GT(refused, 0);
  }
}

TEST(BuiltinPlants, OverrideIsAppliedAndReported) {
  for (const auto& info : ListBuiltinPlants()) {
    SCOPED_TRACE(info.name);
    const PlantModel m = MakeBuiltinPlant(info.name);
    // Pick a continuous-valued parameter and scale it by 1.1 (still physical).
    for (const auto& [name, value] : m.parameters) {
      if (value <= 0 || value == std::floor(value)) continue;
      const PlantModel changed = MakeBuiltinPlant(info.name, {{name, value * 1.1}});
      EXPECT_DOUBLE_EQ(changed.parameters.at(name), value * 1.1) << name;
      break;
    }
  }
}

}  // namespace
}  // namespace vibiso
