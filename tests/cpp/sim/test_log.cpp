// The log (sim/log.hpp) is generated from StepRecord's one field list: every field once, rows
// written in place, views row by row.
#include <gtest/gtest.h>

#include <vpflip/errors.hpp>
#include <vpflip/sim/log.hpp>
#include <vpflip/support/heap_counter.hpp>

#include <set>
#include <stdexcept>
#include <string>

using namespace vpflip;
using sim::FieldInfo;
using sim::SimLog;
using sim::StepRecord;

namespace {

StepRecord record(double t) {
  StepRecord r;
  r.t = t;
  r.state.x.setLinSpaced(t, t + 11.0);
  r.state.R << 1, 2, 3, 4, 5, 6, 7, 8, 9;
  r.allocation.saturated << true, false, false, true;
  r.control.care_status = CareStatus::kNoConvergence;
  r.control.reference.setConstant(-t);
  r.control.gain_held = true;
  return r;
}

}  // namespace

TEST(StepRecordFields, EveryFieldIsListedOnceWithItsCsvColumns) {
  StepRecord probe;
  std::set<std::string> names;
  int count = 0;
  StepRecord::for_each_field(probe, [&](const FieldInfo& f, const auto&) {
    EXPECT_TRUE(names.insert(f.name).second) << "twice: " << f.name;
    EXPECT_GE(f.cols, 1) << f.name;
    EXPECT_LE(f.csv_count, f.cols) << f.name;
    EXPECT_TRUE(f.csv_count == 0 || f.csv_columns != nullptr) << f.name;
    ++count;
  });
  EXPECT_EQ(count, StepRecord::kFieldCount);
  for (const char* required : {"t", "x", "R", "wrench_cmd", "wrench_applied", "alpha", "ct", "saturated"}) {
    EXPECT_TRUE(names.count(required)) << required;  // the design's log arrays
  }
}

TEST(SimLog, AppendWritesEveryFieldRowByRowWithoutAllocating) {
  SimLog log(3, sim::FieldMask{true, true, true});
  const StepRecord a = record(1.0), b = record(2.0);
  vpflip::support::HeapCounter heap;
  log.append(a);
  log.append(b);
  const std::size_t allocations = heap.allocations();
  EXPECT_EQ(allocations, 0u);
  EXPECT_EQ(log.rows(), 2);
  EXPECT_EQ(log.get("t")(1, 0), 2.0);
  EXPECT_EQ(log.get("x")(1, 11), 13.0);
  const auto R = log.get("R");  // row by row: R11, R12, R13, R21, ...
  for (int j = 0; j < 9; ++j) EXPECT_EQ(R(0, j), j + 1.0);
  EXPECT_EQ(log.get("saturated").row(0), Eigen::RowVector4d(1, 0, 0, 1));
  EXPECT_EQ(log.get("care_status")(0, 0), static_cast<double>(CareStatus::kNoConvergence));
  EXPECT_EQ(log.get("gain_held")(0, 0), 1.0);
  EXPECT_EQ(log.get("reference")(1, 5), -2.0);
  log.append(a);
  EXPECT_THROW(log.append(a), std::length_error);
}

TEST(SimLog, ALogWithoutAReferenceLeavesThatFieldOut) {
  SimLog log(2, sim::FieldMask{});
  EXPECT_FALSE(log.has("reference"));
  EXPECT_TRUE(log.has("x"));
  log.append(record(0.0));  // the record's reference is simply not stored
  EXPECT_THROW(log.get("reference"), InvalidArgument);
  EXPECT_EQ(static_cast<int>(log.fields().size()), StepRecord::kFieldCount - 7);  // reference, plant outputs, sensed
}

TEST(SimLog, ACopyHoldsTheRowsWritten) {
  SimLog log(4, sim::FieldMask{});
  log.append(record(1.0));
  const SimLog copy = log;
  log.append(record(2.0));
  EXPECT_EQ(copy.rows(), 1);
  EXPECT_EQ(copy.get("x")(0, 3), 4.0);
  EXPECT_EQ(log.rows(), 2);
}
