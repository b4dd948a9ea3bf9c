#include "vibiso/files/field_hdf5.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "test_util.h"
#include "vibiso/control/adaptive/sine_cosine.h"
#include "vibiso/control/batch/frequency_domain_clear_box.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;

TEST(Hdf5Fields, RoundTripEveryFieldOfANestedOptionsStruct) {
  testing::ScratchDir dir;
  SineCosineOptions o;
  o.frequencies_hz = {60.5, 121.25};
  o.tones = 2;
  o.track = false;
  o.rls.forgetting = 0.9987654321;
  o.rls.initial_covariance = 12.5;
  o.tracker.update_interval_s = 0.3;
  o.tracker.zero_padding = 7;
  o.tracker.refine = false;
  {
    h5::File f(dir.File("o.h5"), h5::File::Mode::kCreate);
    h5::WriteFields(f.CreateGroup("sincos"), o);
    f.Close();
  }
  h5::File f(dir.File("o.h5"), h5::File::Mode::kRead);
  SineCosineOptions back;
  h5::ReadFields(f.OpenGroup("sincos"), &back);
  EXPECT_EQ(back.frequencies_hz, o.frequencies_hz);
  EXPECT_EQ(back.tones, o.tones);
  EXPECT_EQ(back.track, o.track);
  EXPECT_EQ(back.rls.forgetting, o.rls.forgetting);
  EXPECT_EQ(back.rls.initial_covariance, o.rls.initial_covariance);
  EXPECT_EQ(back.tracker.update_interval_s, o.tracker.update_interval_s);
  EXPECT_EQ(back.tracker.zero_padding, o.tracker.zero_padding);
  EXPECT_EQ(back.tracker.refine, o.tracker.refine);
  // The list carries its unit for h5py readers.
  EXPECT_EQ(f.OpenGroup("sincos").OpenDataset("frequencies_hz").GetString("units"), "Hz");
}

std::string ReadError(const std::function<void(const h5::Group&)>& corrupt) {
  testing::ScratchDir dir;
  {
    h5::File f(dir.File("o.h5"), h5::File::Mode::kCreate);
    {
      h5::Group g = f.CreateGroup("fdcb");
      h5::WriteFields(g, FrequencyDomainClearBoxOptions{});
      corrupt(g);
    }
    f.Close();
  }
  h5::File f(dir.File("o.h5"), h5::File::Mode::kRead);
  FrequencyDomainClearBoxOptions back;
  try {
    h5::ReadFields(f.OpenGroup("fdcb"), &back);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    return e.what();
  }
  return "";
}

TEST(Hdf5Fields, AValueOutsideItsRangeNamesTheAttributeAndTheRange) {
  const std::string e = ReadError([](const h5::Group& g) { g.SetDouble("gain", 1.5); });
  EXPECT_THAT(e, HasSubstr("attribute 'gain'"));
  EXPECT_THAT(e, HasSubstr("(0, 1]"));
}

TEST(Hdf5Fields, AnUnknownEnumNameListsTheNames) {
  const std::string e = ReadError([](const h5::Group& g) { g.SetString("allocation", "some"); });
  EXPECT_THAT(e, HasSubstr("attribute 'allocation'"));
  EXPECT_THAT(e, HasSubstr("none, yesno or qp"));
}

TEST(Hdf5Fields, AMissingAttributeIsAnErrorNamingIt) {
  testing::ScratchDir dir;
  {
    h5::File f(dir.File("o.h5"), h5::File::Mode::kCreate);
    f.CreateGroup("empty");
    f.Close();
  }
  h5::File f(dir.File("o.h5"), h5::File::Mode::kRead);
  FrequencyDomainClearBoxOptions back;
  try {
    h5::ReadFields(f.OpenGroup("empty"), &back);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("frequencies_hz"));
  }
}

}  // namespace
}  // namespace vibiso
