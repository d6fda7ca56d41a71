// lockstep/record_batch.hpp without DDS: samples go into a RecordBatch and come out equal, bit
// for bit, in step order; a batch that is malformed in any way gives no sample at all; the
// batch writer writes when full, when a step does not follow, and on flush only.
#include "common/lockstep/record_batch.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace {

namespace dds = scole::dds;
namespace ls = scole::lockstep;

dds::PlantStateSample state(long long k) {
  dds::PlantStateSample s;
  s.run_id = "run-a";
  s.step = k;
  s.t_s = 0.01 * static_cast<double>(k);
  for (int i = 0; i < 6; ++i) {
    s.x.push_back(static_cast<double>(k) + i);
    s.x_dot.push_back(-0.0);
    s.x_ddot.push_back(std::numeric_limits<double>::denorm_min() * i);
  }
  s.u = {1.0 * static_cast<double>(k), 2.0};
  s.u_dot = {3.0, 4.0};
  s.energy_total = 5.0 + static_cast<double>(k);
  s.energy_elastic = 6.0;
  s.energy_mode = {7.0, 8.0};
  return s;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

bool same(const dds::PlantStateSample& a, const dds::PlantStateSample& b) {
  return a.run_id == b.run_id && a.step == b.step && std::memcmp(&a.t_s, &b.t_s, 8) == 0 &&
         same_bits(a.x, b.x) && same_bits(a.x_dot, b.x_dot) && same_bits(a.x_ddot, b.x_ddot) &&
         same_bits(a.u, b.u) && same_bits(a.u_dot, b.u_dot) &&
         std::memcmp(&a.energy_total, &b.energy_total, 8) == 0 &&
         std::memcmp(&a.energy_elastic, &b.energy_elastic, 8) == 0 &&
         same_bits(a.energy_mode, b.energy_mode);
}

dds::RecordBatchSample batch_of(long long first, int n) {
  dds::RecordBatchSample b;
  b.run_id = "run-a";
  for (int i = 0; i < n; ++i) ls::append(b, state(first + i));
  return b;
}

TEST(RecordBatch, SamplesComeOutBitForBitInStepOrder) {
  const dds::RecordBatchSample b = batch_of(7, 5);
  EXPECT_EQ(b.first_step, 7);
  EXPECT_EQ(b.count, 5);
  std::vector<dds::PlantStateSample> out;
  ASSERT_EQ(ls::unpack(b, out), "");
  ASSERT_EQ(out.size(), 5u);
  for (int i = 0; i < 5; ++i) EXPECT_TRUE(same(out[static_cast<size_t>(i)], state(7 + i))) << i;
}

TEST(RecordBatch, ForcesAndMeasurementsToo) {
  dds::RecordBatchSample b;
  b.run_id = "r";
  dds::ActuatorForceSample f;
  f.run_id = "r";
  f.step = 3;
  f.dt_s = 0.01;
  f.F_start = {1, 2, 3};
  f.Fc = {4, 5, 6};
  f.a = {-10, -10, 0};
  f.b = {1, 1, 0};
  f.command_total = {7, 8};
  f.feedback = {9, 10};
  f.force_end = {11, 12};
  ls::append(b, f);
  std::vector<dds::ActuatorForceSample> fo;
  ASSERT_EQ(ls::unpack(b, fo), "");
  ASSERT_EQ(fo.size(), 1u);
  EXPECT_EQ(fo[0].step, 3);
  EXPECT_EQ(fo[0].Fc, f.Fc);
  EXPECT_EQ(fo[0].force_end, f.force_end);
  dds::RecordBatchSample mb;
  mb.run_id = "r";
  dds::MeasurementSample m{"r", 4, {1.5, -2.5}};
  ls::append(mb, m);
  m.step = 5;
  ls::append(mb, m);
  std::vector<dds::MeasurementSample> mo;
  ASSERT_EQ(ls::unpack(mb, mo), "");
  ASSERT_EQ(mo.size(), 2u);
  EXPECT_EQ(mo[1].step, 5);
  EXPECT_EQ(mo[1].values, m.values);
}

TEST(RecordBatch, AMalformedBatchGivesNothing) {
  std::vector<dds::PlantStateSample> out;
  auto bad = [&](dds::RecordBatchSample b) {
    out.assign(3, state(0));
    const std::string why = ls::unpack(b, out);
    return !why.empty();
  };
  const dds::RecordBatchSample good = batch_of(0, 3);
  auto b = good;
  b.count = 0;
  EXPECT_TRUE(bad(b));
  b.count = -1;
  EXPECT_TRUE(bad(b));
  b.count = ls::kRecordBatchMax + 1;
  EXPECT_TRUE(bad(b));
  b = good;
  b.count = 4;  // more samples than the data holds
  EXPECT_TRUE(bad(b));
  b = good;
  b.count = 2;  // data left over
  EXPECT_TRUE(bad(b));
  b = good;
  b.data.pop_back();
  EXPECT_TRUE(bad(b));
  b = good;
  b.data.push_back(0);
  EXPECT_TRUE(bad(b));
  b = good;
  b.sizes[1] = -1;
  EXPECT_TRUE(bad(b));
  b = good;
  b.sizes[1] = 1 << 30;
  EXPECT_TRUE(bad(b));
  b = good;
  b.sizes.pop_back();
  EXPECT_TRUE(bad(b));
  b = good;
  b.first_step = -2;
  EXPECT_TRUE(bad(b));
  b = good;
  b.first_step = std::numeric_limits<long long>::max();
  EXPECT_TRUE(bad(b));
  EXPECT_FALSE(bad(good));
}

// A writer that keeps what it is given.
class KeepWriter final : public dds::Writer<dds::RecordBatchSample> {
 public:
  std::vector<dds::RecordBatchSample>* out;
  explicit KeepWriter(std::vector<dds::RecordBatchSample>* o) : out(o) {}
  void write(const dds::RecordBatchSample& s) override { out->push_back(s); }
  std::size_t matched_readers() override { return 1; }
  bool wait_for_readers(std::size_t, std::chrono::nanoseconds) override { return true; }
  bool wait_for_acknowledgments(std::chrono::nanoseconds) override { return true; }
};

TEST(RecordBatch, WrittenWhenFullWhenAStepDoesNotFollowAndOnFlush) {
  std::vector<dds::RecordBatchSample> written;
  ls::RecordOut<dds::PlantStateSample> r(std::make_unique<KeepWriter>(&written), "t", "run-a", 3);
  r.flush();  // nothing held: nothing written
  EXPECT_TRUE(written.empty());
  for (long long k = 0; k < 7; ++k) r.add(state(k));
  ASSERT_EQ(written.size(), 2u);  // 0..2, 3..5
  EXPECT_EQ(written[0].first_step, 0);
  EXPECT_EQ(written[1].first_step, 3);
  EXPECT_EQ(r.held(), 1);
  r.add(state(9));  // does not follow 6: 6 goes alone
  ASSERT_EQ(written.size(), 3u);
  EXPECT_EQ(written[2].first_step, 6);
  EXPECT_EQ(written[2].count, 1);
  r.flush();
  ASSERT_EQ(written.size(), 4u);
  EXPECT_EQ(written[3].first_step, 9);
  std::vector<dds::PlantStateSample> out;
  for (const auto& b : written) {
    ASSERT_EQ(ls::unpack(b, out), "");
    for (const auto& s : out) EXPECT_TRUE(same(s, state(s.step))) << s.step;
  }
  EXPECT_EQ(r.held(), 0);
}

}  // namespace

namespace {
TEST(RecordBatch, ABatchStaysWithinOneDatagram) {
  std::vector<dds::RecordBatchSample> written;
  ls::RecordOut<dds::MeasurementSample> r(std::make_unique<KeepWriter>(&written), "t", "r", 64);
  // 1000 doubles a sample: 6 fit in kRecordBatchDoubles (6144), the 7th starts a new batch.
  const std::vector<double> v(1000, 1.0);
  for (long long k = 0; k < 7; ++k) r.add(dds::MeasurementSample{"r", k, v});
  ASSERT_EQ(written.size(), 1u);
  EXPECT_EQ(written[0].count, 6);
  EXPECT_LE(written[0].data.size(), ls::kRecordBatchDoubles);
  // A sample larger than the bound goes alone.
  r.add(dds::MeasurementSample{"r", 7, std::vector<double>(7000, 2.0)});
  ASSERT_EQ(written.size(), 2u);
  EXPECT_EQ(written[1].count, 1);
  EXPECT_EQ(written[1].first_step, 6);
  r.flush();
  ASSERT_EQ(written.size(), 3u);
  EXPECT_EQ(written[2].first_step, 7);
  EXPECT_EQ(written[2].data.size(), 7000u);
}
}  // namespace
