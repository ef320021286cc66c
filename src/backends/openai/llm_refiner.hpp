// The refiner as a prompt: the model reads the driver's words into intent
// and slots; the same words, temperature 0, are answered from a cache.
//
// Private to scadas_backend_openai.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <string_view>

#include "llm_session.hpp"
#include "scadas/core/refiner.hpp"

namespace scadas::llm {

class LlmRefiner final : public Refiner {
 public:
  explicit LlmRefiner(std::shared_ptr<LlmSession> s) : s_(std::move(s)) {}

  Result<RefinedQuery> Refine(std::string_view utterance, const RefinerContext& ctx) override;

 private:
  std::shared_ptr<LlmSession> s_;
  std::map<std::string, RefinedQuery> cache_;
};

}  // namespace scadas::llm
