// lockstep::Inbox without DDS: an in-process reader feeds it. Every kind of bad sample is
// rejected and counted, never applied; good samples come out by step.
#include <gtest/gtest.h>

#include <cmath>
#include <deque>
#include <limits>
#include <vector>

#include "common/lockstep/lockstep.hpp"

// The runtime knows no application topic: the test names its own.
constexpr const char* kTopicMeasurement = "test/measurement";

namespace {

using scole::dds::MeasurementSample;

// A reader whose samples the test puts in.
class FakeReader final : public scole::dds::Reader<MeasurementSample> {
 public:
  std::deque<MeasurementSample>* queue;
  explicit FakeReader(std::deque<MeasurementSample>* q) : queue(q) {}
  std::size_t take_from(std::vector<MeasurementSample>& out, std::vector<scole::dds::Source>* from,
                        std::chrono::nanoseconds) override {
    const std::size_t n = queue->size();
    for (auto& s : *queue) out.push_back(s);
    if (from != nullptr) from->resize(from->size() + n);
    queue->clear();
    return n;
  }
  std::size_t matched_writers() override { return 1; }
  bool wait_for_writers(std::size_t, std::chrono::nanoseconds) override { return true; }
};

struct InboxTest : ::testing::Test {
  std::deque<MeasurementSample> q;
  scole::lockstep::Inbox<MeasurementSample> inbox{
      std::make_unique<FakeReader>(&q), "run-a", /*last_step=*/9,
      [](const MeasurementSample& m) -> std::string {
        if (m.values.size() != 2) return "wrong length";
        return scole::lockstep::all_finite(m.values) ? "" : "NaN";
      }};
  void put(const std::string& run, long long step, std::vector<double> v) {
    q.push_back({run, step, std::move(v)});
  }
};

TEST_F(InboxTest, GoodSamplesByStep) {
  put("run-a", 1, {1, 2});
  put("run-a", 0, {3, 4});
  EXPECT_TRUE(inbox.poll(std::chrono::nanoseconds(0)));
  ASSERT_TRUE(inbox.has(0));
  EXPECT_EQ(inbox.pop(0).values[0], 3);
  EXPECT_EQ(inbox.pop(1).values[0], 1);
  EXPECT_EQ(inbox.rejected(), 0);
}

TEST_F(InboxTest, BadSamplesRejectedAndCounted) {
  put("run-a", 0, {1, 2});
  inbox.poll(std::chrono::nanoseconds(0));
  inbox.pop(0);                // step 0 done
  put("run-b", 1, {1, 2});     // another run
  put("run-a", 0, {1, 2});     // a step already done
  put("run-a", 1, {NAN, 2});   // NaN
  put("run-a", 1, {1, 2, 3});  // wrong length
  put("run-a", 10, {1, 2});    // beyond the run
  put("run-a", -1, {1, 2});    // negative step
  put("run-a", 1, {5, 6});     // good
  put("run-a", 1, {7, 8});     // duplicate of a pending step
  inbox.poll(std::chrono::nanoseconds(0));
  EXPECT_EQ(inbox.rejected(), 7);
  ASSERT_TRUE(inbox.has(1));
  EXPECT_EQ(inbox.pop(1).values[0], 5);  // the first good one, never the duplicate
  EXPECT_FALSE(inbox.has(1));
}

TEST_F(InboxTest, PopMakesEarlierStepsStale) {
  put("run-a", 2, {1, 2});
  put("run-a", 3, {1, 2});
  inbox.poll(std::chrono::nanoseconds(0));
  inbox.pop(3);
  EXPECT_FALSE(inbox.has(2));
  put("run-a", 2, {1, 2});
  inbox.poll(std::chrono::nanoseconds(0));
  EXPECT_EQ(inbox.rejected(), 1);
}

}  // namespace

// all_finite tells finite values (zeros of both signs, subnormals, the largest double) from
// infinities and NaNs, wherever they stand in the vector.
TEST(AllFinite, FiniteValuesPassInfinitiesAndNaNsFail) {
  using scole::lockstep::all_finite;
  const double big = std::numeric_limits<double>::max();
  const double sub = std::numeric_limits<double>::denorm_min();
  EXPECT_TRUE(all_finite({}));
  EXPECT_TRUE(all_finite({0.0, -0.0, sub, -sub, big, -big, 1.5}));
  for (double bad :
       {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
        std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::signaling_NaN()})
    for (size_t at = 0; at < 11; ++at) {
      std::vector<double> v(11, -big);
      v[at] = bad;
      EXPECT_FALSE(all_finite(v)) << bad << " at " << at;
    }
}

// The writer binding: an inbox on the in-process bus takes samples only from the participant
// the latest grant names for the member meant to write them.
namespace {

namespace dds = scole::dds;
namespace ls = scole::lockstep;

struct GateTest : ::testing::Test {
  static constexpr std::uint32_t kDomain = (1u << 22) + 11;
  ls::ProcessOptions options() {
    ls::ProcessOptions o;
    o.run_id = "run-a";
    o.domain = kDomain;
    o.vendor = dds::Vendor::InProcess;
    o.steps = 10;
    o.name = o.component = "controller";
    o.key = kKey;
    return o;
  }
  const std::string kKey = std::string(64, 'b');
  long long seq_ = 0;
  std::unique_ptr<dds::Participant> orchestrator =
      dds::make_participant(dds::Vendor::InProcess, kDomain);
  std::unique_ptr<dds::Writer<dds::StepGrantSample>> grants =
      orchestrator->make_writer<dds::StepGrantSample>(ls::kTopicGrant, {true});
  ls::Participant node{options()};
  ls::Inbox<MeasurementSample> inbox{
      node.dds().make_reader<MeasurementSample>(kTopicMeasurement), "run-a", 9,
      [](const MeasurementSample&) { return std::string(); },       &node,   "sensors"};
  std::unique_ptr<dds::Participant> sensors =
      dds::make_participant(dds::Vendor::InProcess, kDomain);
  std::unique_ptr<dds::Participant> outsider =
      dds::make_participant(dds::Vendor::InProcess, kDomain);
  std::unique_ptr<dds::Writer<MeasurementSample>> w_sensors =
      sensors->make_writer<MeasurementSample>(kTopicMeasurement);
  std::unique_ptr<dds::Writer<MeasurementSample>> w_outsider =
      outsider->make_writer<MeasurementSample>(kTopicMeasurement);

  // A grant as the orchestrator writes it: numbered and proven with the run key.
  dds::StepGrantSample proven(std::vector<std::pair<std::string, const dds::Participant*>> members,
                              long long step_max = 9) {
    dds::StepGrantSample g;
    g.run_id = "run-a";
    g.step_max = step_max;
    for (auto& [name, p] : members) {
      g.member_name.push_back(name);
      g.member_id.push_back(p->id().hex());
    }
    g.seq = ++seq_;
    g.proof = ls::grant_proof(kKey, g);
    return g;
  }
  void grant(std::vector<std::pair<std::string, const dds::Participant*>> members) {
    grants->write(proven(std::move(members)));
    node.poll_grants(std::chrono::nanoseconds(0));
  }
};

TEST_F(GateTest, OnlyTheBoundWriterTakesAStep) {
  grant({{"sensors", sensors.get()}, {"controller", &node.dds()}});
  // The forgeries come first, for this step and the next: neither may take the step's place.
  w_outsider->write({"run-a", 0, {666}});
  w_outsider->write({"run-a", 1, {666}});
  w_sensors->write({"run-a", 0, {1}});
  EXPECT_TRUE(inbox.poll(std::chrono::nanoseconds(0)));
  ASSERT_TRUE(inbox.has(0));
  EXPECT_FALSE(inbox.has(1));
  EXPECT_EQ(inbox.pop(0).values[0], 1);
  EXPECT_EQ(inbox.rejected(), 2);
  const auto by = inbox.rejected_by();
  ASSERT_EQ(by.size(), 1u);
  EXPECT_EQ(by.begin()->first, outsider->id());
  EXPECT_EQ(by.begin()->second, 2);
}

TEST_F(GateTest, AnotherMembersSampleIsRefused) {
  grant({{"sensors", sensors.get()}, {"plant", outsider.get()}});
  w_outsider->write({"run-a", 0, {666}});  // the plant writing the sensors' topic
  inbox.poll(std::chrono::nanoseconds(0));
  EXPECT_FALSE(inbox.has(0));
  EXPECT_EQ(inbox.rejected(), 1);
}

// A grant counts only with the orchestrator's proof, later than the last taken, and from the
// orchestrator's participant once known: a forgery (no proof, a made-up one, the proof of other
// fields), a replay of an earlier grant and a copy written by another participant are refused,
// each counted against its writer, and neither grants a step nor changes the roster.
TEST_F(GateTest, OnlyTheOrchestratorsProvenGrantsAreTaken) {
  grant({{"sensors", sensors.get()}});
  ASSERT_EQ(node.granted(), 9);
  const int roster = node.roster_version();
  const dds::StepGrantSample early = proven({{"sensors", sensors.get()}}, 9);
  dds::StepGrantSample g = proven({{"sensors", outsider.get()}}, 20);
  dds::StepGrantSample none = g, made_up = g, other_fields = g;
  none.proof.clear();
  made_up.proof = std::string(64, '0');
  other_fields.step_max = 30;  // the proof of step_max 20
  for (const auto* forged : {&none, &made_up, &other_fields}) grants->write(*forged);
  node.poll_grants(std::chrono::nanoseconds(0));
  EXPECT_EQ(node.granted(), 9);
  EXPECT_EQ(node.roster_version(), roster);
  grants->write(g);  // the real one, then a replay of one before it
  grants->write(early);
  node.poll_grants(std::chrono::nanoseconds(0));
  EXPECT_EQ(node.granted(), 20);
  const int roster_g = node.roster_version();
  EXPECT_NE(roster_g, roster);
  // A later grant, proven, but written by the outsider's participant.
  std::unique_ptr<dds::Writer<dds::StepGrantSample>> copier =
      outsider->make_writer<dds::StepGrantSample>(ls::kTopicGrant, {true});
  copier->write(proven({{"sensors", sensors.get()}}, 40));
  node.poll_grants(std::chrono::nanoseconds(0));
  EXPECT_EQ(node.granted(), 20);
  EXPECT_EQ(node.roster_version(), roster_g);
  const auto& refused = node.grants_refused();
  ASSERT_EQ(refused.size(), 2u);
  EXPECT_EQ(refused.at(orchestrator->id()), 4);  // three forgeries and the replay
  EXPECT_EQ(refused.at(outsider->id()), 1);
}

// A node's Status proves the member on its own participant: the proof checks with the run key,
// the token and the writer's participant, and a copy said to come from another proves nothing.
TEST_F(GateTest, AStatusProvesItsWriter) {
  std::unique_ptr<dds::Reader<dds::StatusSample>> r =
      orchestrator->make_reader<dds::StatusSample>(ls::kTopicStatus, {true});
  node.status(ls::Running, 3, 0, "step 3");
  node.status(ls::Running, 4, 0, "step 4");
  std::vector<dds::StatusSample> got;
  std::vector<dds::Source> from;
  r->take_from(got, &from, std::chrono::nanoseconds(0));
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].seq + 1, got[1].seq);
  for (const auto& s : got) {
    EXPECT_EQ(ls::status_proof(kKey, s, "", node.dds().id()), s.proof);
    EXPECT_NE(ls::status_proof(kKey, s, "", outsider->id()), s.proof);
    EXPECT_NE(ls::status_proof(std::string(64, 'c'), s, "", node.dds().id()), s.proof);
  }
  dds::StatusSample changed = got[1];
  changed.state = ls::Failed;
  EXPECT_NE(ls::status_proof(kKey, changed, "", node.dds().id()), changed.proof);
}

TEST_F(GateTest, AMemberNamedLaterIsTakenOnceAGrantNamesIt) {
  grant({{"plant", outsider.get()}});
  w_sensors->write({"run-a", 0, {1}});  // the sensors, not named yet: waits
  inbox.poll(std::chrono::nanoseconds(0));
  EXPECT_FALSE(inbox.has(0));
  grant({{"plant", outsider.get()}, {"sensors", sensors.get()}});
  inbox.poll(std::chrono::nanoseconds(0));
  ASSERT_TRUE(inbox.has(0));
  EXPECT_EQ(inbox.pop(0).values[0], 1);
  EXPECT_EQ(inbox.rejected(), 0);
}

}  // namespace
