// The study store (server/study_store.h): durable records reloaded after a kill, a torn last
// line reported and ignored, balanced assignment, Latin-square orders, answers checked.
#include "gairl/server/study_store.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <set>

#include "gairl/core/error.h"
#include "study_fixture.h"

namespace gairl::test {
namespace {

class StudyStoreTest : public StudyDirTest {
 protected:
  void SetUp() override {
    StudyDirTest::SetUp();
    study_ = load_study_config(study_file());
  }
  std::filesystem::path out() const { return dir_ / "out"; }
  static std::string tok(int i) { return "token-of-participant-" + std::to_string(i); }
  nlohmann::json good_answers() const {
    return {{"mental", 7}, {"keys", "goal/fail"}, {"notes", "ok"}};
  }
  StudyConfig study_;
};

TEST(StudyDesign, BalancedConditionIsTheLeastFilledWithTiesByTheDraw) {
  EXPECT_EQ(balanced_condition({3, 1, 2}, 0.99), 1);
  EXPECT_EQ(balanced_condition({2, 2, 5}, 0.0), 0);
  EXPECT_EQ(balanced_condition({2, 2, 5}, 0.49), 0);
  EXPECT_EQ(balanced_condition({2, 2, 5}, 0.5), 1);
  EXPECT_EQ(balanced_condition({0, 0, 0}, 0.999999), 2);
}

// Williams' design: each item once in each position (per square), and each ordered pair of
// neighbours equally often over all rows.
void check_latin_square(int n) {
  const int rows = latin_square_rows(n);
  EXPECT_EQ(rows, n % 2 == 0 ? n : 2 * n);
  std::vector<std::vector<int>> at(static_cast<size_t>(n),
                                   std::vector<int>(static_cast<size_t>(n)));
  std::map<std::pair<int, int>, int> pairs;
  for (int r = 0; r < rows; ++r) {
    const std::vector<int> row = latin_square_row(n, r);
    ASSERT_EQ(std::set<int>(row.begin(), row.end()).size(), static_cast<size_t>(n));
    for (int j = 0; j < n; ++j)
      ++at[static_cast<size_t>(row[static_cast<size_t>(j)])][static_cast<size_t>(j)];
    for (int j = 0; j + 1 < n; ++j)
      ++pairs[{row[static_cast<size_t>(j)], row[static_cast<size_t>(j + 1)]}];
  }
  for (const auto& item : at)
    for (int count : item) EXPECT_EQ(count, rows / n) << "n=" << n;
  EXPECT_EQ(pairs.size(), static_cast<size_t>(n * (n - 1))) << "n=" << n;
  for (const auto& [pair, count] : pairs) EXPECT_EQ(count, rows / n) << "n=" << n;
}

TEST(StudyDesign, LatinSquareRowsAreBalanced) {
  EXPECT_EQ(latin_square_row(2, 0), (std::vector<int>{0, 1}));
  EXPECT_EQ(latin_square_row(2, 1), (std::vector<int>{1, 0}));
  EXPECT_EQ(latin_square_row(4, 0), (std::vector<int>{0, 1, 3, 2}));
  EXPECT_EQ(latin_square_row(3, 2), latin_square_row(3, 8));  // rows repeat
  for (int n = 2; n <= 7; ++n) check_latin_square(n);
}

TEST_F(StudyStoreTest, TwelveArrivalsFillTwoConditionsSixAndSixTheSameWayForTheSameSeed) {
  auto assign = [&](const std::filesystem::path& where) {
    StudyStore store(study_, where);
    std::vector<std::string> got;
    for (int i = 0; i < 12; ++i) {
      store.arrive("", tok(i));
      got.push_back(store.consent(tok(i), true).condition);
    }
    EXPECT_EQ(store.condition_counts(), (std::map<std::string, int>{{"a", 6}, {"b", 6}}));
    return got;
  };
  const std::vector<std::string> first = assign(out());
  EXPECT_EQ(assign(dir_ / "again"), first);
  // After each pair of arrivals both conditions hold as many.
  for (size_t i = 1; i < first.size(); i += 2) EXPECT_NE(first[i], first[i - 1]) << i;
  StudyConfig other = study_;
  other.seed = 99;
  StudyStore store(other, dir_ / "other-seed");
  std::vector<std::string> got;
  for (int i = 0; i < 12; ++i) {
    store.arrive("", tok(i));
    got.push_back(store.consent(tok(i), true).condition);
  }
  EXPECT_NE(got, first);  // the ties are drawn from the seed
}

TEST_F(StudyStoreTest, SessionOrdersAlternateWithinEachCondition) {
  StudyStore store(study_, out());
  std::map<std::string, std::vector<std::vector<std::string>>> orders;
  for (int i = 0; i < 8; ++i) {
    store.arrive("", tok(i));
    const StudyParticipant p = store.consent(tok(i), true);
    orders[p.condition].push_back(p.order);
    // The participant's steps put the sessions in their order.
    const std::vector<int> steps = store.steps(p);
    EXPECT_EQ(study_.steps[static_cast<size_t>(steps[2])].id, p.order[0]);
    EXPECT_EQ(study_.steps[static_cast<size_t>(steps[3])].id, p.order[1]);
  }
  for (const auto& [cond, list] : orders) {
    ASSERT_EQ(list.size(), 4u) << cond;
    for (size_t k = 0; k < list.size(); ++k)
      EXPECT_EQ(list[k], (k % 2 == 0 ? std::vector<std::string>{"first", "second"}
                                     : std::vector<std::string>{"second", "first"}))
          << cond << " " << k;
  }
}

TEST_F(StudyStoreTest, AKilledStoreReopensWithEveryAcknowledgedRecordAndReportsATornLine) {
  {
    StudyStore store(study_, out());
    store.arrive("alice", tok(1));
    store.arrive("bob", tok(2));
    store.arrive("carol", tok(3));
    store.consent(tok(1), true);
    store.step_done(tok(1), "instructions");
    store.consent(tok(2), false);
    // Destroyed here without any closing step: every record was fdatasync'ed when acknowledged.
  }
  // A kill in the middle of the next write leaves a line without its end.
  {
    std::ofstream f(out() / "study.jsonl", std::ios::app | std::ios::binary);
    f << R"({"record":"consent","participant":"carol","agr)";
  }
  const StudyStore store(study_, out());
  EXPECT_NE(store.warning().find("study.jsonl:8"), std::string::npos) << store.warning();
  EXPECT_NE(store.warning().find("torn"), std::string::npos) << store.warning();
  const auto alice = store.by_id("alice");
  ASSERT_TRUE(alice);
  EXPECT_EQ(alice->consent, "agreed");
  EXPECT_EQ(alice->step, 2);  // consent and instructions done: at the first session
  EXPECT_FALSE(alice->condition.empty());
  EXPECT_EQ(alice->order.size(), 2u);
  EXPECT_EQ(store.by_id("bob")->consent, "declined");
  EXPECT_TRUE(store.by_id("bob")->condition.empty());  // a decline is not assigned
  EXPECT_EQ(store.by_id("carol")->consent, "");        // the torn consent was never acknowledged
  EXPECT_EQ(store.participants().size(), 3u);
}

TEST_F(StudyStoreTest, AReopenedStoreContinuesEveryParticipantAndAppendsAfterTheCut) {
  std::string condition;
  {
    StudyStore store(study_, out());
    store.arrive("alice", tok(1));
    condition = store.consent(tok(1), true).condition;
  }
  {
    std::ofstream f(out() / "study.jsonl", std::ios::app | std::ios::binary);
    f << "{\"record\":";
  }
  {
    StudyStore store(study_, out());
    ASSERT_FALSE(store.warning().empty());
    const auto p = store.find(tok(1));  // the same token still opens the same participant
    ASSERT_TRUE(p);
    EXPECT_EQ(p->id, "alice");
    EXPECT_EQ(p->condition, condition);
    store.step_done(tok(1), "instructions");
    store.step_done(tok(1), p->order[0]);
    store.step_done(tok(1), p->order[1]);
    store.answer(tok(1), "tlx", good_answers());
  }
  const StudyStore store(study_, out());
  EXPECT_TRUE(store.warning().empty()) << store.warning();  // the torn line was cut durably
  const auto p = store.by_id("alice");
  EXPECT_EQ(p->step, 5);  // at completion
  EXPECT_EQ(p->answers.at("tlx"), good_answers());
}

TEST_F(StudyStoreTest, StepsGoInOrderAndADeclineEndsTheStudy) {
  StudyStore store(study_, out());
  store.arrive("", tok(1));
  EXPECT_THROW(store.step_done(tok(1), "instructions"), InvalidState);  // consent first
  EXPECT_THROW(store.step_done(tok(1), "consent"), InvalidState);       // consent by consent()
  store.consent(tok(1), true);
  EXPECT_THROW(store.consent(tok(1), true), InvalidState);
  EXPECT_THROW(store.answer(tok(1), "tlx", good_answers()), InvalidState);  // not there yet
  EXPECT_THROW(store.step_done(tok(1), "nope"), InvalidState);
  store.arrive("", tok(2));
  store.consent(tok(2), false);
  EXPECT_THROW(store.step_done(tok(2), "instructions"), InvalidState);
  EXPECT_FALSE(store.find("no such token"));
  EXPECT_THROW(store.consent("no such token", true), InvalidState);
}

TEST_F(StudyStoreTest, AnIdArrivesOnceAndArrivalsStopAtMaxParticipants) {
  study_.max_participants = 2;
  StudyStore store(study_, out());
  store.arrive("alice", tok(1));
  EXPECT_THROW(store.arrive("alice", tok(2)), InvalidState);
  const StudyParticipant g = store.arrive("", tok(3));
  EXPECT_TRUE(g.generated);
  EXPECT_EQ(g.id.rfind("p-2-", 0), 0u) << g.id;
  EXPECT_THROW(store.arrive("dave", tok(4)), InvalidState);
}

TEST_F(StudyStoreTest, AnswersAreCheckedAgainstTheItems) {
  StudyStore store(study_, out());
  store.arrive("", tok(1));
  const StudyParticipant p = store.consent(tok(1), true);
  store.step_done(tok(1), "instructions");
  store.step_done(tok(1), p.order[0]);
  store.step_done(tok(1), p.order[1]);
  auto error = [&](const nlohmann::json& answers) {
    try {
      store.answer(tok(1), "tlx", answers);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error({{"mental", 22}, {"keys", "good/bad"}})
                .find("item 'mental' must be an integer in [1, 21]"),
            std::string::npos);
  EXPECT_NE(
      error({{"mental", 3}, {"keys", "other"}}).find("item 'keys' must be one of its 2 options"),
      std::string::npos);
  EXPECT_NE(error({{"keys", "good/bad"}}).find("item 'mental' is required"), std::string::npos);
  EXPECT_NE(error({{"mental", 3}, {"keys", "good/bad"}, {"x", 1}}).find("no item 'x'"),
            std::string::npos);
  EXPECT_NE(error({{"mental", 3}, {"keys", "good/bad"}, {"notes", "12345678901"}})
                .find("item 'notes' must be a text of at most 10 characters"),
            std::string::npos);
  EXPECT_NE(error(nlohmann::json::array()).find("must be an object"), std::string::npos);
  // Nothing of the refused answers was recorded; ten UTF-8 characters are ten, not 20 bytes.
  EXPECT_EQ(store.by_id(p.id)->step, 4);
  const StudyParticipant done =
      store.answer(tok(1), "tlx", {{"mental", 21}, {"keys", "good/bad"}, {"notes", "äöüäöüäöüä"}});
  EXPECT_EQ(done.step, 5);
  EXPECT_EQ(done.answers.at("tlx").size(), 3u);
}

TEST_F(StudyStoreTest, AStoreOfAnotherStudyIsRefused) {
  { StudyStore store(study_, out()); }
  StudyConfig other = study_;
  other.name = "other";
  try {
    StudyStore store(other, out());
    FAIL() << "opened";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("the store of study \"unit\", not of \"other\""),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gairl::test
