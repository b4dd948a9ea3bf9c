// How the report names its inputs (issue 19): relative to the report's folder, so a report
// moved with its inputs, or published, shows no temporary or home folders.
#include <gtest/gtest.h>

#include <string>

#include "vibiso/report/report_sections.h"
#include "vibiso/report/section_builder.h"

namespace vibiso {
namespace {

TEST(ShownPath, IsRelativeToTheReportFolder) {
  EXPECT_EQ(ShownPath("/tmp/x/demo-work/model.h5", "/tmp/x/demo"), "../demo-work/model.h5");
  EXPECT_EQ(ShownPath("/tmp/x/demo/inputs/a.h5", "/tmp/x/demo"), "inputs/a.h5");
  EXPECT_EQ(ShownPath("/tmp/x/./demo-work/../demo-work/m.h5", "/tmp/x/demo"), "../demo-work/m.h5");
}

TEST(ShownPath, WithoutAFolderIsThePathAsGiven) {
  EXPECT_EQ(ShownPath("/tmp/x/model.h5", ""), "/tmp/x/model.h5");
  EXPECT_EQ(ShownPath("", "/tmp/x"), "");
}

TEST(BuilderPaths, RelativisesFilePathsAndKeepsObjectPaths) {
  report_internal::Builder b;
  b.report_dir = "/tmp/x/demo";
  EXPECT_EQ(b.Paths("true plant (/tmp/x/demo-work/log.h5 /truth/plant)"),
            "true plant (../demo-work/log.h5 /truth/plant)");
  EXPECT_EQ(b.Paths("identified (okid, /tmp/x/demo-work/model.h5)"),
            "identified (okid, ../demo-work/model.h5)");
  EXPECT_EQ(b.Paths("no path here"), "no path here");
}

}  // namespace
}  // namespace vibiso
