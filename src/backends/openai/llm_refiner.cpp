// The model as the refiner (see llm_refiner.hpp).
#include "llm_refiner.hpp"

#include "scadas/core/utterance.hpp"

namespace scadas::llm {

Result<RefinedQuery> LlmRefiner::Refine(std::string_view utterance, const RefinerContext& ctx) {
  // Temperature 0 and the same input give the same refinement: reuse it, a
  // revisit's repeated question then costs no call.
  std::string key = NormalizeUtterance(utterance) + "|" + ctx.pending_function.value_or("") +
                    (ctx.metric_units ? "|metric" : "");
  if (auto it = cache_.find(key); it != cache_.end()) {
    RefinedQuery q = it->second;
    q.utterance = std::string(utterance);
    q.usage = {};
    return q;
  }
  auto system =
      PromptLibrary::Fill(s_->Template("refiner.txt"),
                          {{"pending", ctx.pending_function.value_or("none")},
                           {"metric_rule", ctx.metric_units ? "; a bare number is km/h" : ""}});
  if (!system.ok()) return system.status();
  ChatRequest req;
  req.module = "refiner";
  req.response_format = s_->schemas["refiner"];
  RefinedQuery q;
  q.utterance = std::string(utterance);
  Result<ChatResponse> r = s_->Call(req, *system, std::string(utterance), &q.usage);
  if (!r.ok()) return r.status();
  Result<nlohmann::json> j = JsonObjectIn(r->content, "refiner");
  if (!j.ok()) return j.status();
  if (Status st = MetadataFromJson(*j, &q.metadata); !st.ok())
    return Status::InvalidArgument("refiner: " + st.message());
  q.refined = j->value("refined", std::string(utterance));
  ModuleUsage usage = q.usage;
  q.usage = {};
  cache_[key] = q;
  q.usage = usage;
  return q;
}

}  // namespace scadas::llm
