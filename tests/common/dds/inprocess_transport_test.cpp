// The in-process vendor's contract (dds/transport.hpp, common/dds/inprocess_transport.cpp):
// matching, FIFO order, transient_local late joiners per key, blocking and polling take,
// unmatching on destruction. Each test uses its own domain id (170..179) and topic.
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "common/dds/transport.hpp"

namespace scole::dds {
namespace {

using namespace std::chrono_literals;

ProbeSample probe(const std::string& run_id, std::int64_t step) {
  return ProbeSample{run_id, step, {static_cast<double>(step), -0.0}};
}

TEST(InProcessTransport, VendorNameRoundTrips) {
  EXPECT_EQ(to_string(Vendor::InProcess), "inprocess");
  EXPECT_EQ(vendor_from_string("inprocess"), Vendor::InProcess);
  auto p = make_participant(Vendor::InProcess, 170);
  EXPECT_EQ(p->vendor(), Vendor::InProcess);
  EXPECT_EQ(p->domain_id(), 170u);
}

TEST(InProcessTransport, MatchesSameTopicTypeAndDomainOnly) {
  auto a = make_participant(Vendor::InProcess, 171);
  auto b = make_participant(Vendor::InProcess, 171);
  auto other_domain = make_participant(Vendor::InProcess, 172);
  auto w1 = a->make_writer<ProbeSample>("t");
  auto w2 = b->make_writer<ProbeSample>("t");
  auto r1 = b->make_reader<ProbeSample>("t");
  auto r2 = a->make_reader<ProbeSample>("t");
  auto other_topic = a->make_reader<ProbeSample>("u");
  auto other_type = a->make_reader<MeasurementSample>("t");
  auto far = other_domain->make_reader<ProbeSample>("t");
  EXPECT_EQ(w1->matched_readers(), 2u);
  EXPECT_EQ(w2->matched_readers(), 2u);
  EXPECT_EQ(r1->matched_writers(), 2u);
  EXPECT_EQ(r2->matched_writers(), 2u);
  EXPECT_EQ(other_topic->matched_writers(), 0u);
  EXPECT_EQ(other_type->matched_writers(), 0u);
  EXPECT_EQ(far->matched_writers(), 0u);
  EXPECT_TRUE(w1->wait_for_readers(2, 0s));
  EXPECT_FALSE(w1->wait_for_readers(3, 1ms));
  EXPECT_TRUE(w1->wait_for_acknowledgments(0s));
}

TEST(InProcessTransport, DeliversToEveryReaderInWriteOrder) {
  auto p = make_participant(Vendor::InProcess, 173);
  auto w = p->make_writer<ProbeSample>("fifo");
  auto r1 = p->make_reader<ProbeSample>("fifo");
  auto r2 = p->make_reader<ProbeSample>("fifo");
  for (std::int64_t k = 0; k < 100; ++k) w->write(probe("run", k));
  for (auto* r : {r1.get(), r2.get()}) {
    std::vector<ProbeSample> got;
    EXPECT_EQ(r->take(got, 0s), 100u);
    ASSERT_EQ(got.size(), 100u);
    for (std::int64_t k = 0; k < 100; ++k) EXPECT_TRUE(got[k] == probe("run", k)) << k;
    EXPECT_EQ(r->take(got, 0s), 0u);
  }
}

// A sample handed back is storage only: what a later take returns is exactly what was
// written then, whatever the sample handed back held (longer, shorter, another run id).
TEST(InProcessTransport, SamplesHandedBackLeaveLaterSamplesExact) {
  auto p = make_participant(Vendor::InProcess, 179);
  auto w = p->make_writer<ProbeSample>("give_back");
  auto r = p->make_reader<ProbeSample>("give_back");
  std::vector<ProbeSample> got;
  for (std::int64_t k = 0; k < 20; ++k) {
    ProbeSample s{k % 2 ? "a-much-longer-run-id-than-the-first" : "r", k,
                  std::vector<double>(static_cast<size_t>(k % 5), 0.5 * static_cast<double>(k))};
    w->write(s);
    got.clear();
    ASSERT_EQ(r->take(got, 0s), 1u);
    EXPECT_TRUE(got[0] == s) << k;
    r->give_back(std::move(got[0]));
    if (k % 3 == 0) r->give_back(probe("other", 1000 + k));  // more than one handed back
  }
}

TEST(InProcessTransport, LateTransientLocalReaderGetsTheLastSamplePerKey) {
  auto p = make_participant(Vendor::InProcess, 174);
  const EndpointQos durable{true};
  auto w = p->make_writer<StatusSample>("status", durable);
  auto volatile_writer = p->make_writer<StatusSample>("status");
  StatusSample s;
  s.run_id = "run";
  for (const char* c : {"plant", "sensors", "plant"}) {
    s.component = c;
    ++s.step;
    w->write(s);
  }
  volatile_writer->write(s);
  auto late = p->make_reader<StatusSample>("status", durable);
  auto late_volatile = p->make_reader<StatusSample>("status");
  // A durable reader needs a durable writer (DDS's requested-vs-offered rule).
  EXPECT_EQ(late->matched_writers(), 1u);
  EXPECT_EQ(late_volatile->matched_writers(), 2u);
  std::vector<StatusSample> got;
  ASSERT_EQ(late->take(got, 0s), 2u);
  // Key order: ("run","plant") before ("run","sensors"); plant's is its second sample.
  EXPECT_EQ(got[0].component, "plant");
  EXPECT_EQ(got[0].step, 2);
  EXPECT_EQ(got[1].component, "sensors");
  EXPECT_EQ(got[1].step, 1);
  got.clear();
  EXPECT_EQ(late_volatile->take(got, 0s), 0u);
}

TEST(InProcessTransport, BlockingTakeIsWokenByAWriteFromAnotherThread) {
  auto p = make_participant(Vendor::InProcess, 175);
  auto w = p->make_writer<ProbeSample>("wake");
  auto r = p->make_reader<ProbeSample>("wake");
  std::mutex m;
  std::condition_variable cv;
  bool reader_started = false;
  std::vector<ProbeSample> got;
  std::size_t taken = 0;
  std::thread reader([&] {
    {
      std::lock_guard<std::mutex> lock(m);
      reader_started = true;
    }
    cv.notify_one();
    taken = r->take(got, 60s);
  });
  {
    std::unique_lock<std::mutex> lock(m);
    cv.wait(lock, [&] { return reader_started; });
  }
  const auto t0 = std::chrono::steady_clock::now();
  w->write(probe("run", 7));
  reader.join();
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 30s);  // woken, not timed out
  ASSERT_EQ(taken, 1u);
  EXPECT_TRUE(got[0] == probe("run", 7));
}

TEST(InProcessTransport, WaitForWritersIsWokenByAWriterMadeInAnotherThread) {
  auto p = make_participant(Vendor::InProcess, 176);
  auto r = p->make_reader<CommandSample>("cmd");
  std::unique_ptr<Writer<CommandSample>> w;
  std::thread maker([&] { w = p->make_writer<CommandSample>("cmd"); });
  EXPECT_TRUE(r->wait_for_writers(1, 60s));
  maker.join();
  EXPECT_TRUE(w->wait_for_readers(1, 60s));
}

TEST(InProcessTransport, ZeroTimeoutTakeReturnsAtOnceWhenEmpty) {
  auto p = make_participant(Vendor::InProcess, 177);
  auto r = p->make_reader<ProbeSample>("poll");
  std::vector<ProbeSample> got;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 100000; ++i) ASSERT_EQ(r->take(got, 0s), 0u);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 5s);  // ~ns each; 5 s is noise headroom
  EXPECT_FALSE(r->take(got, 1ms) > 0);
}

TEST(InProcessTransport, DestructionUnmatches) {
  auto p = make_participant(Vendor::InProcess, 178);
  auto w = p->make_writer<ProbeSample>("gone");
  auto r = p->make_reader<ProbeSample>("gone");
  {
    auto r2 = p->make_reader<ProbeSample>("gone");
    EXPECT_EQ(w->matched_readers(), 2u);
  }
  EXPECT_EQ(w->matched_readers(), 1u);
  w.reset();
  EXPECT_EQ(r->matched_writers(), 0u);
  auto w2 = p->make_writer<ProbeSample>("gone");
  EXPECT_EQ(r->matched_writers(), 1u);
  p.reset();  // endpoints outlive their participant
  w2->write(probe("run", 1));
  std::vector<ProbeSample> got;
  EXPECT_EQ(r->take(got, 0s), 1u);
}

}  // namespace
}  // namespace scole::dds
