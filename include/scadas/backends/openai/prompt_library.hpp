// PromptLibrary: the prompt templates and tool schemas of prompts/.
//
// The build embeds every file of prompts/; Load() can overlay a directory
// given at run time (a team tuning a prompt edits a copy, no rebuild), file by
// file. Templates hold {{name}} placeholders that Fill() replaces.
#pragma once

#include <map>
#include <string>

#include "scadas/core/status.hpp"

namespace scadas {

class PromptLibrary {
 public:
  // The embedded files, overlaid by the files of override_dir when not empty.
  // kNotFound when override_dir does not exist.
  static Result<PromptLibrary> Load(const std::string& override_dir = "");

  // The text of one file ("responder.txt", "tools.json"); kNotFound if absent.
  Result<std::string> Get(const std::string& name) const;

  // Replaces every {{key}}; a placeholder without a value is kInvalidArgument
  // naming it, so a template typo is caught at start, not mid-drive.
  static Result<std::string> Fill(const std::string& tmpl,
                                  const std::map<std::string, std::string>& values);

 private:
  std::map<std::string, std::string> files_;
};

}  // namespace scadas
