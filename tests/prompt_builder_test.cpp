// Token counting against the API's own figures, and the bounded builder.
#include "scadas/backends/openai/prompt_builder.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "scadas/backends/openai/prompt_library.hpp"
#include "scadas/core/realdata.hpp"

namespace scadas {
namespace {

nlohmann::json RealData(const std::string& rel) {
  std::optional<std::filesystem::path> dir = RealDataDir();
  if (!dir) return nullptr;
  std::ifstream in(*dir / "openai" / rel);
  if (!in) return nullptr;
  return nlohmann::json::parse(in);
}

TEST(TokenCounter, MatchesTheApiUsageOfTheReferenceExamples) {
  TokenCounter counter;
  int checked = 0;
  for (const char* name : {"chat_default", "chat_logprobs", "chat_functions_tool_calls"}) {
    nlohmann::json req = RealData(std::string(name) + ".request.json");
    nlohmann::json res = RealData(std::string(name) + ".response.json");
    if (req.is_null() || res.is_null()) GTEST_SKIP() << kNoRealData;
    int estimate = counter.CountMessages(req["messages"]) +
                   counter.CountTools(req.value("tools", nlohmann::json()));
    int actual = res["usage"]["prompt_tokens"];
    std::printf("%-28s estimate %4d  api %4d  (%+.0f%%)\n", name, estimate, actual,
                100.0 * (estimate - actual) / actual);
    EXPECT_NEAR(estimate, actual, std::max(1.0, 0.15 * actual)) << name;
    ++checked;
  }
  EXPECT_EQ(checked, 3);
}

TEST(TokenCounter, ReconcileMovesEstimatesTowardTheServersCount) {
  TokenCounter c;
  nlohmann::json msgs = {{{"role", "user"}, {"content", "what speed is safe in this fog"}}};
  int raw = c.Estimate(msgs, nullptr);
  for (int i = 0; i < 10; ++i) c.Reconcile(c.Estimate(msgs, nullptr), raw * 2);
  EXPECT_NEAR(c.Estimate(msgs, nullptr), raw * 2, raw * 0.1);
}

TEST(PromptBuilder, KeepsNewestTurnsVerbatimAndFoldsTheRest) {
  TokenCounter c;
  PromptBudget budget;
  budget.responder = 300;
  PromptBuilder b(&c, budget, HistoryMode::kBounded);
  std::vector<ConversationTurn> history;
  for (int i = 0; i < 40; ++i) {
    history.push_back({"recommend a safe speed number " + std::to_string(i),
                       "I recommend 30 MPH. Apply it?",
                       i == 3 ? "set_speed {\"speed\":30} ok" : ""});
  }
  PromptStats stats;
  nlohmann::json m =
      b.Build("responder", "You are the voice of the car.", history, "and now?", nullptr, &stats);
  EXPECT_LE(stats.estimated_tokens, 300);
  EXPECT_GT(stats.turns_verbatim, 0);
  EXPECT_EQ(stats.turns_verbatim + stats.turns_summarised, 40);
  EXPECT_EQ(m.back()["content"], "and now?");
  EXPECT_EQ(m[0]["role"], "system");
  // The summary keeps the decision made long ago.
  EXPECT_NE(m[1]["content"].get<std::string>().find("set_speed"), std::string::npos);
  // The newest turn is there word for word.
  EXPECT_EQ(m[m.size() - 3]["content"], "recommend a safe speed number 39");

  PromptBuilder all(&c, budget, HistoryMode::kUnbounded);
  PromptStats s2;
  all.Build("responder", "You are the voice of the car.", history, "and now?", nullptr, &s2);
  EXPECT_EQ(s2.turns_verbatim, 40);
  EXPECT_GT(s2.estimated_tokens, 3 * stats.estimated_tokens);
}

TEST(PromptLibrary, EmbedsEveryPromptAndFillsPlaceholders) {
  auto lib = PromptLibrary::Load();
  ASSERT_TRUE(lib.ok());
  for (const char* f : {"refiner.txt", "vision.txt", "responder.txt", "actuator.txt", "tools.json",
                        "schemas.json"}) {
    EXPECT_TRUE(lib->Get(f).ok()) << f;
  }
  auto filled = PromptLibrary::Fill("speed {{v}} in {{u}}", {{"v", "40"}, {"u", "MPH"}});
  ASSERT_TRUE(filled.ok());
  EXPECT_EQ(*filled, "speed 40 in MPH");
  EXPECT_FALSE(PromptLibrary::Fill("speed {{v}} in {{units}}", {{"v", "40"}}).ok());
  EXPECT_FALSE(PromptLibrary::Load("/nonexistent/prompts").ok());
}

}  // namespace
}  // namespace scadas
