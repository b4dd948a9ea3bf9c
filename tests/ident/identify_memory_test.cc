// EstimateIdentifyMemory: the dominant arrays of each method for the given orders and record,
// as documented in ident/identify.h, and the option each estimate names.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "vibiso/ident/identify.h"

namespace vibiso {
namespace {

using ::testing::HasSubstr;

constexpr double kIdentifyMemoryBytesPerDouble = 8.0;

TEST(EstimateIdentifyMemory, ClearBoxCountsTheGramItsFactorAndTheStoredRegressor) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kClearBox;
  o.order = 1000;
  const double r = 1000.0 * 6 + 1000.0 * 4;  // na q + nb m
  const IdentifyMemoryEstimate qr = EstimateIdentifyMemory(o, 4, 6, 40000);
  EXPECT_DOUBLE_EQ(qr.bytes, kIdentifyMemoryBytesPerDouble * (2 * r * r + (40000 - 1000) * r));
  EXPECT_THAT(qr.what, HasSubstr("--order 1000"));
  EXPECT_THAT(qr.advice, HasSubstr("--solver cholesky"));
  o.solver = ArxSolver::kCholesky;
  const IdentifyMemoryEstimate llt = EstimateIdentifyMemory(o, 4, 6, 40000);
  EXPECT_DOUBLE_EQ(llt.bytes, kIdentifyMemoryBytesPerDouble * 2 * r * r);
  o.input_order = 10;  // nb
  EXPECT_DOUBLE_EQ(EstimateIdentifyMemory(o, 4, 6, 40000).bytes,
                   kIdentifyMemoryBytesPerDouble * 2 * (6000.0 + 40) * (6000.0 + 40));
}

TEST(EstimateIdentifyMemory, AnAutomaticOrderIsEstimatedAtTheTopOfItsSweep) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kClearBox;
  o.solver = ArxSolver::kCholesky;
  o.automatic_order = true;
  o.max_order = 300;
  const double r = 300.0 * (6 + 4);
  EXPECT_DOUBLE_EQ(EstimateIdentifyMemory(o, 4, 6, 40000).bytes,
                   kIdentifyMemoryBytesPerDouble * 2 * r * r);
  EXPECT_THAT(EstimateIdentifyMemory(o, 4, 6, 40000).what, HasSubstr("--max-order"));
}

TEST(EstimateIdentifyMemory, OkidN4sidAndFrfNameTheirOwnOption) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kOkid;
  o.order = 100;
  const double r = 100.0 * (4 + 6) + 4;
  EXPECT_DOUBLE_EQ(EstimateIdentifyMemory(o, 4, 6, 10000).bytes,
                   kIdentifyMemoryBytesPerDouble * 2 * r * r);
  o.method = IdentifyMethod::kN4sid;
  o.block_rows = 50;
  const double lags = 2.0 * 50 * (4 + 6);
  EXPECT_DOUBLE_EQ(EstimateIdentifyMemory(o, 4, 6, 10000).bytes,
                   kIdentifyMemoryBytesPerDouble * 3 * lags * lags);
  EXPECT_THAT(EstimateIdentifyMemory(o, 4, 6, 10000).what, HasSubstr("--block-rows 50"));
  o.method = IdentifyMethod::kFrf;
  o.welch.segment_length = 1 << 20;
  const IdentifyMemoryEstimate big = EstimateIdentifyMemory(o, 4, 6, 1 << 22);
  o.welch.segment_length = 1 << 10;
  EXPECT_GT(big.bytes, 500 * EstimateIdentifyMemory(o, 4, 6, 1 << 22).bytes);
  EXPECT_THAT(big.what, HasSubstr("--segment-length"));
}

TEST(EstimateIdentifyMemory, ARecordTooShortForTheOrdersIsLeftToTheMethodsOwnError) {
  IdentifyOptions o;
  o.method = IdentifyMethod::kN4sid;
  o.block_rows = 100000;
  EXPECT_EQ(EstimateIdentifyMemory(o, 2, 2, 2000).bytes, 0.0);
  o.method = IdentifyMethod::kClearBox;
  o.order = 500;  // r = 2000 regressors > N - p = 1500
  EXPECT_EQ(EstimateIdentifyMemory(o, 2, 2, 2000).bytes, 0.0);
}

}  // namespace
}  // namespace vibiso
